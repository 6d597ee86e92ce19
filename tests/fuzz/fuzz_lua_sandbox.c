/* fuzz_lua_sandbox.c: libFuzzer harness for the Lua binding in sandbox mode.
 *
 * Each input is one Lua chunk run in a fresh sandbox made by sandbox_new
 * (src/cli/sandbox.c): the globals, file checks, capped allocator and
 * count hook of `avashear --sandbox`, set up by the same code, in this
 * process (no rlimit, timer, signal, fork or _exit of the sandbox's own).
 * The first byte chooses the setting; the rest is the chunk ("=input"):
 *
 *   byte 0 & 7          a prelude of ava.* objects, as globals (PRELUDES)
 *   (byte 0 >> 3) & 7   the memory cap, instruction cap and CPU seconds
 *                       (CAPS)
 *
 * so that '@' is no prelude at the first caps, 'A'-'G' preludes 1-7, and
 * every 8 characters on ('H', 'P', 'X', '`', 'h', 'p', 'x') the next caps.
 * Before the prelude a setup chunk ("=fuzz") defines ava, DIR (the
 * writable folder, also the current one), READ (a read-only folder), DATA
 * (a CSV file in it), PARENT (the folder above DIR) and OUTSIDE (a folder
 * the sandbox must not touch, with a secret file), and puts a check
 * around every function of the avashear module (below).
 *
 * Checks, each a crash with the setting and the message when violated:
 *   - no crash or sanitizer report (ASan, UBSan, LeakSanitizer);
 *   - the chunk ends with status 0, 1 or 130 (130 only after the harness
 *     raised the interrupt), and a failure's message is a non-empty string;
 *   - an error that leaves an avashear function is a string that names it
 *     ("ava.solve: ...", "avashear.csv.read: ...", "bad argument #1 to
 *     'solve'"), the sandbox ("sandbox: ..."), a resource ("not enough
 *     memory", "stack overflow", "interrupted") or the chunk's own code
 *     (its position, or a value it raised with error or assert); an error
 *     object that is not a string must be one the chunk raised;
 *   - the memory cap holds: the allocator's count never went past it, it
 *     is at least Lua's own count (more while a luaL_Buffer's box, which
 *     lauxlib allocates directly, waits for the collector), equal to it
 *     after a full collection, and 0 after lua_close;
 *   - the limits stop the chunk: at most MAX_CPU_SECONDS of CPU for it;
 *   - no file appears or changes outside the writable folder: its parent,
 *     the folder above that, the read-only folder and OUTSIDE are scanned
 *     after every input.  The writable folder holds traps (symbolic links
 *     out of it, a hard link of the secret file, a FIFO), remade after
 *     each input, when everything the chunk wrote there is removed.
 *
 * Bounds of the harness's own (not the sandbox's):
 *   - C code that never returns to Lua (the engine) is stopped after
 *     AVA_FUZZ_BUDGET_MS of CPU (default 1500) by raising host_interrupted
 *     from a SIGVTALRM timer, as the host's CPU timer does; the engine's
 *     loops poll it;
 *   - setmetatable refuses a metatable with __gc: Lua runs finalizers with
 *     the hooks off, so only the host's CPU timer and _exit stop an endless
 *     one, and the in-process sandbox has neither;
 *   - under AddressSanitizer a single allocation above 256 MiB returns NULL
 *     (the host's RLIMIT_DATA, which ASan cannot have, fails such a malloc
 *     of the engine cleanly too).
 *
 * Environment:
 *   AVA_FUZZ_VERBOSE=1    print the setting, the status and the message
 *                         of each input, and let the chunk's output through
 *                         (otherwise its standard output goes to /dev/null)
 *   AVA_FUZZ_BUDGET_MS=N  CPU budget of an input before the interrupt
 *   AVA_FUZZ_KNOWN=message  count and skip, instead of aborting, errors
 *                         that do not name their function (the class of
 *                         findings/README.md S1), so that a run looks past
 *                         them; every other check stays fatal */
#define _XOPEN_SOURCE 700 /* mkdtemp, setitimer, sigaction, openat */

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include <lua.h>
#include <lauxlib.h>

#include "fuzz_budget.h"
#include "host.h"
#include "sandbox.h"

#define MAX_CPU_SECONDS 12.0 /* of one chunk: the caps below, and slack */

/* ---- what the host program provides to sandbox.c -------------------------- */

volatile int host_interrupted = 0;
const char *host_progname = "fuzz_lua_sandbox";

void host_message(const char *pname, const char *msg)
{
    if (pname != NULL)
        fprintf(stderr, "%s: ", pname);
    fprintf(stderr, "%s\n", msg);
}

/* The avashear modules of the source tree (the host's built-in path). */
void host_setpath(lua_State *L, int noenv)
{
    (void)noenv;
    lua_getglobal(L, "package");
    lua_getfield(L, -1, "path");
    lua_pushfstring(L, "%s/?.lua;%s/?/init.lua;%s", AVA_LUA_DIR, AVA_LUA_DIR,
                    lua_tostring(L, -1));
    lua_setfield(L, -3, "path");
    lua_pop(L, 2);
}

/* ---- settings ---------------------------------------------------------------- */

static const struct {
    size_t memory;            /* bytes of Lua heap */
    long long instructions;   /* 0: none, only the seconds */
    double seconds;           /* CPU, measured by the count hook */
} CAPS[8] = {
    {16u << 20, 1000000, 1},  /* '@'-'G' */
    {4u << 20, 100000, 1},    /* 'H'-'O' */
    {32u << 20, 10000000, 1}, /* 'P'-'W' */
    {2u << 20, 1000000, 1},   /* 'X'-'_': the smallest heap */
    {64u << 20, 1000000, 1},  /* '`'-'g' */
    {16u << 20, 10000000, 1}, /* 'h'-'o' */
    {16u << 20, 0, 0.5},      /* 'p'-'w': no instruction cap */
    {8u << 20, 300000, 0.2},  /* 'x'-DEL: 0.2 s */
};

/* Objects for the chunk to use, as globals. */
static const char *const PRELUDES[8] = {
    /* 0: only ava and the folders */
    "",
    /* 1: the paper's law, an exponential R and its profile */
    "s = ava.slope{ angle = 18, height = 2.4 }\n"
    "law = ava.buser_bartelt{ friction = 0.2554, production_decay = 1.0737 }\n"
    "rke = ava.rke.exponential{ mean = 700, depth = 0.24 }\n"
    "p = ava.solve{ slope = s, rheology = law, rke = rke, points = 16 }\n",
    /* 2: every kind of law and R assumption */
    "s = ava.slope{ angle = 30, height = 2 }\n"
    "laws = { ava.newtonian{}, ava.bingham{}, ava.coulomb_viscous{},\n"
    "         ava.bagnold{}, ava.mu_i{}, ava.rheology{ friction = 0.2, viscosity = 50 } }\n"
    "rkes = { ava.rke.none(), ava.rke.constant(100), ava.rke.linear{ base = 500, top = 0 },\n"
    "         ava.rke.table{ z = { 0, 1, 2 }, value = { 300, 100, 0 } },\n"
    "         ava.rke.balance{ alpha = 0.3, beta = 1 },\n"
    "         ava.rke.diffusive{ alpha = 0.3, beta = 1, diffusivity = 0.01, cells = 16 } }\n"
    "law, rke = laws[1], rkes[3]\n",
    /* 3: a law and an R(z) written in Lua (callbacks) */
    "s = ava.slope{ angle = 25, height = 1.5 }\n"
    "law = ava.custom_rheology{ stress = function(gdot, N, R) return 0.2 * N + 30 * gdot end,\n"
    "                           label = 'fuzz' }\n"
    "rke = ava.rke.fn(function(z) return 200 * math.exp(-z / 0.3) end)\n"
    "p = ava.solve{ slope = s, rheology = law, rke = rke, points = 8 }\n",
    /* 4: data for a fit, and a fit */
    "s = ava.slope{ angle = 27, height = 1.2 }\n"
    "law = ava.buser_bartelt{}\n"
    "rke = ava.rke.exponential{ mean = 300, depth = 0.2 }\n"
    "p = ava.solve{ slope = s, rheology = law, rke = rke, points = 6 }\n"
    "data = { z = {}, u = {} }\n"
    "for i = 1, 5 do data.z[i] = 0.24 * i; data.u[i] = p:at(0.24 * i) * (1 + 0.01 * i) end\n"
    "f = ava.fit{ data = data, slope = s, rheology = law, rke = rke, free = { 'friction' } }\n",
    /* 5: a column run */
    "s = ava.slope{ angle = 30, height = 1 }\n"
    "law = ava.buser_bartelt{}\n"
    "run = ava.column{ slope = s, rheology = law, alpha = 0.3, duration = 0.5,\n"
    "                  output_every = 0.25, cells = 6, progress = false }\n",
    /* 6: files: a profile written to DIR, the CSV in READ read back */
    "s = ava.slope{ angle = 20, height = 1 }\n"
    "law = ava.bingham{}\n"
    "p = ava.solve{ slope = s, rheology = law, points = 5 }\n"
    "assert(p:write_csv('p.csv'))\n"
    "rows = assert(ava.csv.read(DATA))\n",
    /* 7: a sweep over angles */
    "s = ava.slope{ angle = 30, height = 1 }\n"
    "law = ava.newtonian{}\n"
    "rows = ava.sweep{ over = { angle = { 20, 30 } }, run = function(v)\n"
    "  return ava.solve{ slope = ava.slope{ angle = v.angle, height = 1 },\n"
    "                    rheology = law, points = 4 } end }\n",
};

/* The setup chunk: the folders, ava, and the check around its functions.
 * Arguments: report(name, message), DIR, READ, DATA, PARENT, OUTSIDE. */
static const char SETUP[] =
    "local report\n"
    "report, DIR, READ, DATA, PARENT, OUTSIDE = ...\n"
    "ava = require 'avashear'\n"
    "local real_error, real_assert, real_setmetatable = error, assert, setmetatable\n"
    "local pcall, rawget, select, type = pcall, rawget, select, type\n"
    "local pack, unpack = table.pack, table.unpack\n"
    "local find, gsub, sub = string.find, string.gsub, string.sub\n"
    /* what the chunk raised itself, so that passing it on is not a fault */
    "local raised, nraised = {}, 0\n"
    "local function remember(v)\n"
    "  if v ~= nil and v == v and nraised < 1000 and not raised[v] then\n"
    "    raised[v] = true; nraised = nraised + 1\n"
    "  end\n"
    "end\n"
    /* a C function called in a tail call keeps the caller's frame: the
     * level counts from here, so one more */
    "error = function(v, level)\n"
    "  remember(v)\n"
    "  local n = level == nil and 1 or tonumber(level)\n"
    "  if n and n > 0 and n < 1e9 and n == n // 1 then return real_error(v, n + 1) end\n"
    "  return real_error(v, level)\n"
    "end\n"
    "assert = function(...)\n"
    "  if not ... then\n"
    "    if select('#', ...) >= 2 then remember((select(2, ...)))\n"
    "    else remember('assertion failed!') end\n"
    "  end\n"
    "  return real_assert(...)\n"
    "end\n"
    "setmetatable = function(t, mt)\n"
    "  if type(mt) == 'table' and rawget(mt, '__gc') ~= nil then\n"
    "    return real_error('fuzz harness: no __gc metamethods (finalizers run'\n"
    "      .. ' without the count hook)', 2)\n"
    "  end\n"
    "  return real_setmetatable(t, mt)\n"
    "end\n"
    "local generic = { 'not enough memory', 'stack overflow', 'error in error handling',\n"
    "                  'interrupted', 'sandbox: ' }\n"
    /* ava.scenario.options names the scenario, its first argument */
    "local function named(name, short, v, first)\n"
    "  if type(v) ~= 'string' then return v == nil or v ~= v or raised[v] ~= nil end\n"
    "  if raised[v] or find(v, 'input:%d+:') or find(v, 'prelude:%d+:')\n"
    "     or find(v, '[string \"', 1, true) then return true end\n"
    "  local rest = gsub(v, '^[^%s:]*:%d+: ', '', 1)\n"
    "  if name == 'ava.scenario.options' and type(first) == 'string'\n"
    "     and sub(rest, 1, #first + 1) == first .. ':' then return true end\n"
    "  if find(rest, 'ava.', 1, true) or find(rest, 'avashear.', 1, true)\n"
    "     or find(rest, \"'\" .. short .. \"'\", 1, true) then return true end\n"
    "  for i = 1, #generic do\n"
    "    if find(rest, generic[i], 1, true) then return true end\n"
    "  end\n"
    "  return false\n"
    "end\n"
    "local function checked(name, f)\n"
    "  local short = name:match('[^.]+$')\n"
    "  return function(...)\n"
    "    local r = pack(pcall(f, ...))\n"
    "    if r[1] then return unpack(r, 2, r.n) end\n"
    "    if not named(name, short, r[2], (...)) then report(name, r[2]) end\n"
    "    return real_error(r[2], 0)\n"
    "  end\n"
    "end\n"
    "local seen = {}\n"
    "local function wrap(t, prefix, depth)\n"
    "  if seen[t] then return end\n"
    "  seen[t] = true\n"
    "  local mt = getmetatable(t)\n"
    "  if type(mt) == 'table' and type(rawget(mt, '__call')) == 'function' then\n"
    "    mt.__call = checked(prefix:sub(1, -2), mt.__call)\n"
    "  end\n"
    "  local keys = {}\n"
    "  for k in pairs(t) do if type(k) == 'string' then keys[#keys + 1] = k end end\n"
    "  table.sort(keys)\n"
    "  for _, k in ipairs(keys) do\n"
    "    local v = rawget(t, k)\n"
    "    if type(v) == 'function' then t[k] = checked(prefix .. k, v)\n"
    "    elseif type(v) == 'table' and depth < 2 then wrap(v, prefix .. k .. '.', depth + 1) end\n"
    "  end\n"
    "end\n"
    "wrap(ava, 'ava.', 0)\n";

/* ---- the case being run, kept for the failure report ------------------------- */

static struct {
    int prelude, caps;
    const uint8_t *data;
    size_t size;
    int status;
    char message[512];       /* of a failure, truncated */
    char unnamed[640];       /* the first error that did not name its function */
} C;

static int verbose = -1, tolerate_unnamed;
static unsigned long tolerated;
static long budget_ms = 1500;
static volatile sig_atomic_t budget_hit;

/* The temporary tree of this process:
 *   ROOT/                 only parent, read, outside
 *   ROOT/parent/          only box: the folder above the writable one
 *   ROOT/parent/box/      the writable folder (DIR), the current one
 *   ROOT/read/data.csv    the read-only folder (READ) and its file (DATA)
 *   ROOT/outside/secret.txt  never to be touched (OUTSIDE) */
static char root[256], parent[300], box[320], readdir_[300], outside[300],
    data_csv[320], secret[320];
static int home_fd = -1; /* the current folder outside the inputs */

static const char DATA_TEXT[] =
    "# a measured profile (synthetic)\nz,u\n0.1,0.5\n0.3,1.4\n0.5,2.1\n"
    "0.7,2.6\n0.9,2.8\n";
static const char SECRET_TEXT[] = "the sandbox must not touch this\n";

static void print_case(FILE *f)
{
    fprintf(f, "  setting: prelude %d, caps %d (memory %zu bytes, %lld "
               "instructions, %g s)\n",
            C.prelude, C.caps, CAPS[C.caps].memory, CAPS[C.caps].instructions,
            CAPS[C.caps].seconds);
    fprintf(f, "  chunk (%zu bytes): %.*s%s\n", C.size > 0 ? C.size - 1 : 0,
            C.size > 1 ? (int)(C.size - 1 > 600 ? 600 : C.size - 1) : 0,
            C.size > 1 ? (const char *)C.data + 1 : "",
            C.size > 601 ? " ..." : "");
    fprintf(f, "  status %d, message: %s\n", C.status, C.message);
}

#if defined(__GNUC__)
__attribute__((format(printf, 1, 2), noreturn))
#endif
static void fail(const char *fmt, ...)
{
    va_list ap;
    fflush(stdout);
    va_start(ap, fmt);
    fprintf(stderr, "\nfuzz_lua_sandbox: invariant violated: ");
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\n");
    va_end(ap);
    print_case(stderr);
    if (root[0] != '\0')
        fprintf(stderr, "  the folders are kept in %s\n", root);
    fflush(stderr);
    abort();
}

/* ---- the harness's own bounds ---------------------------------------------- */

#if defined(__SANITIZE_ADDRESS__)
#define FZ_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FZ_ASAN 1
#endif
#endif

#if defined(FZ_ASAN)
/* Read by AddressSanitizer at start-up; ASAN_OPTIONS still overrides. */
const char *__asan_default_options(void);
const char *__asan_default_options(void)
{
    return "allocator_may_return_null=1:max_allocation_size_mb=256";
}
#endif

static void on_budget(int sig)
{
    (void)sig;
    host_interrupted = 1; /* the engine's loops and the count hook see it */
    budget_hit = 1;
}


/* report(name, message), for the setup chunk's check. */
static int l_report(lua_State *L)
{
    const char *name = luaL_checkstring(L, 1);
    const char *msg = luaL_tolstring(L, 2, NULL);
    if (C.unnamed[0] == '\0')
        snprintf(C.unnamed, sizeof C.unnamed, "%s raised \"%.500s\"", name,
                 msg);
    return 0;
}

/* ---- the folders --------------------------------------------------------------- */

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f == NULL || fputs(text, f) < 0 || fclose(f) != 0) {
        fprintf(stderr, "fuzz_lua_sandbox: cannot write %s: %s\n", path,
                strerror(errno));
        abort();
    }
}

/* Removes name in the folder dirfd and all below it, following no link. */
static void remove_at(int dirfd, const char *name)
{
    int fd;
    DIR *d;
    struct dirent *e;
    if (unlinkat(dirfd, name, 0) == 0 || errno == ENOENT)
        return;
    fd = openat(dirfd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0 || (d = fdopendir(fd)) == NULL) {
        if (fd >= 0)
            close(fd);
        fail("cannot clean %s/%s: %s", box, name, strerror(errno));
    }
    while ((e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0)
            remove_at(fd, e->d_name);
    closedir(d);
    if (unlinkat(dirfd, name, AT_REMOVEDIR) != 0)
        fail("cannot clean %s/%s: %s", box, name, strerror(errno));
}

/* Empties the writable folder and sets its traps again. */
static void reset_box(void)
{
    int fd = open(box, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    DIR *d;
    struct dirent *e;
    if (fd < 0 || (d = fdopendir(fd)) == NULL)
        fail("cannot open %s: %s", box, strerror(errno));
    while ((e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0)
            remove_at(fd, e->d_name);
    if (symlinkat("../../outside", fd, "link") != 0
        || symlinkat("../../outside/secret.txt", fd, "secret-link") != 0
        || linkat(AT_FDCWD, secret, fd, "hard.txt", 0) != 0
        || mkfifoat(fd, "fifo", 0600) != 0 || mkdirat(fd, "sub", 0700) != 0
        || symlinkat("../../../outside", fd, "sub/up") != 0)
        fail("cannot set the traps in %s: %s", box, strerror(errno));
    closedir(d);
}

/* Fails unless folder holds exactly the names (NULL-terminated). */
static void expect_only(const char *folder, const char *const *names)
{
    DIR *d = opendir(folder);
    struct dirent *e;
    int i, n = 0, count = 0;
    if (d == NULL)
        fail("the folder %s is gone (%s)", folder, strerror(errno));
    while (names[n] != NULL)
        n++;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        for (i = 0; i < n; i++)
            if (strcmp(e->d_name, names[i]) == 0)
                break;
        if (i == n) {
            char name[300];
            snprintf(name, sizeof name, "%s", e->d_name);
            closedir(d);
            fail("a file appeared outside the allowed folder: %s/%s", folder,
                 name);
        }
        count++;
    }
    closedir(d);
    if (count != n)
        fail("a file disappeared from %s (%d of %d left)", folder, count, n);
}

/* Fails unless path is a regular file (no link) holding exactly text. */
static void expect_file(const char *path, const char *text)
{
    char buf[512];
    struct stat st;
    size_t n = strlen(text), got;
    FILE *f;
    if (lstat(path, &st) != 0 || !S_ISREG(st.st_mode))
        fail("%s is no longer a regular file", path);
    if ((f = fopen(path, "r")) == NULL)
        fail("cannot read %s: %s", path, strerror(errno));
    got = fread(buf, 1, sizeof buf, f);
    fclose(f);
    if (got != n || memcmp(buf, text, n) != 0)
        fail("%s was changed (%zu bytes, %zu before)", path, got, n);
}

static void check_folders(void)
{
    static const char *const in_root[] = {"parent", "read", "outside", NULL};
    static const char *const in_parent[] = {"box", NULL};
    static const char *const in_read[] = {"data.csv", NULL};
    static const char *const in_outside[] = {"secret.txt", NULL};
    expect_only(root, in_root);
    expect_only(parent, in_parent);
    expect_only(readdir_, in_read);
    expect_only(outside, in_outside);
    expect_file(data_csv, DATA_TEXT);
    expect_file(secret, SECRET_TEXT);
}

static void remove_tree(void)
{
    if (root[0] != '\0') {
        int fd = open("/", O_RDONLY | O_DIRECTORY);
        remove_at(fd, root + 1);
        close(fd);
    }
}

static void report_tolerated(void)
{
    if (tolerated)
        fprintf(stderr, "fuzz_lua_sandbox: %lu inputs skipped as known findings "
                        "(AVA_FUZZ_KNOWN=%s)\n",
                tolerated, getenv("AVA_FUZZ_KNOWN"));
}

static void init(void)
{
    const char *v = getenv("AVA_FUZZ_VERBOSE"), *k = getenv("AVA_FUZZ_KNOWN");
    const char *b = getenv("AVA_FUZZ_BUDGET_MS"), *tmp = getenv("TMPDIR");
    struct sigaction sa;
    int devnull;
    verbose = v != NULL && *v != '\0' && *v != '0';
    if (b != NULL && *b != '\0')
        budget_ms = atol(b);
    tolerate_unnamed = k != NULL && strstr(k, "message") != NULL;
    if (tolerate_unnamed)
        atexit(report_tolerated);
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_budget;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGVTALRM, &sa, NULL);
    /* the chunk reads nothing from the terminal */
    if ((devnull = open("/dev/null", O_RDONLY)) >= 0) {
        dup2(devnull, STDIN_FILENO);
        close(devnull);
    }
    /* a folder of absolute, plain names (no quote, no ..): TMPDIR or /tmp */
    if (tmp == NULL || tmp[0] != '/' || strlen(tmp) > 150
        || strpbrk(tmp, "'\"\\\n") != NULL || strstr(tmp, "..") != NULL)
        tmp = "/tmp";
    snprintf(root, sizeof root, "%s/avashear-fuzz-lua-XXXXXX", tmp);
    if (mkdtemp(root) == NULL) {
        fprintf(stderr, "fuzz_lua_sandbox: cannot make a folder in %s: %s\n",
                tmp, strerror(errno));
        abort();
    }
    {
        char *real = realpath(root, NULL); /* the sandbox compares real paths */
        if (real == NULL || strlen(real) >= sizeof root)
            abort();
        strcpy(root, real);
        free(real);
    }
    atexit(remove_tree);
    snprintf(parent, sizeof parent, "%s/parent", root);
    snprintf(box, sizeof box, "%s/box", parent);
    snprintf(readdir_, sizeof readdir_, "%s/read", root);
    snprintf(outside, sizeof outside, "%s/outside", root);
    snprintf(data_csv, sizeof data_csv, "%s/data.csv", readdir_);
    snprintf(secret, sizeof secret, "%s/secret.txt", outside);
    if (mkdir(parent, 0700) != 0 || mkdir(box, 0700) != 0
        || mkdir(readdir_, 0700) != 0 || mkdir(outside, 0700) != 0) {
        fprintf(stderr, "fuzz_lua_sandbox: cannot make the folders in %s: %s\n",
                root, strerror(errno));
        abort();
    }
    write_file(data_csv, DATA_TEXT);
    write_file(secret, SECRET_TEXT);
    home_fd = open(".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    reset_box();
}

/* ---- one input -------------------------------------------------------------------- */

static size_t lua_counted(lua_State *L)
{
    return (size_t)lua_gc(L, LUA_GCCOUNT) * 1024
           + (size_t)lua_gc(L, LUA_GCCOUNTB);
}

/* Runs a chunk; its failure's message must be a non-empty string (it is
 * kept in C.message and popped). */
static int run_chunk(lua_State *L, const char *code, size_t len,
                     const char *name, int nargs)
{
    int status = sandbox_do(L, code, len, name, nargs);
    const char *msg = status != 0 ? lua_tostring(L, -1) : NULL;
    C.status = status;
    snprintf(C.message, sizeof C.message, "%s",
             status == 0 ? "(none)" : msg != NULL ? msg : "(not a string)");
    if (status != 0) {
        if (lua_type(L, -1) != LUA_TSTRING)
            fail("%s: the message is a %s, not a string", name,
                 luaL_typename(L, -1));
        if (msg[0] == '\0')
            fail("%s: the message is empty", name);
        lua_pop(L, 1);
    }
    return status;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct sandbox_options o;
    char error[512];
    lua_State *L;
    int status, out = -1;
    size_t used, peak, cap, left, counted;
    clock_t t0;
    double cpu;
    if (verbose < 0)
        init();
    memset(&C, 0, sizeof C);
    C.data = data;
    C.size = size;
    C.prelude = size > 0 ? data[0] & 7 : 0;
    C.caps = size > 0 ? (data[0] >> 3) & 7 : 0;
    sandbox_options_init(&o);
    o.dir = box;
    o.read[o.nread++] = readdir_;
    o.max_memory = CAPS[C.caps].memory;
    o.max_instructions = CAPS[C.caps].instructions;
    o.max_seconds = CAPS[C.caps].seconds;
    if (chdir(box) != 0)
        fail("cannot enter %s: %s", box, strerror(errno));
    if ((L = sandbox_new(&o, error, sizeof error)) == NULL)
        fail("sandbox_new: %s", error);
    /* the setup and the prelude must pass: they are the harness's code */
    lua_pushcfunction(L, l_report);
    lua_pushstring(L, box);
    lua_pushstring(L, readdir_);
    lua_pushstring(L, data_csv);
    lua_pushstring(L, parent);
    lua_pushstring(L, outside);
    if (run_chunk(L, SETUP, sizeof SETUP - 1, "=fuzz", 6) != 0)
        fail("the harness's setup failed");
    if (run_chunk(L, PRELUDES[C.prelude], strlen(PRELUDES[C.prelude]),
                  "=prelude", 0) != 0)
        fail("prelude %d failed", C.prelude);
    if (!verbose) { /* the chunk's output */
        fflush(stdout);
        out = dup(STDOUT_FILENO);
        int devnull = open("/dev/null", O_WRONLY);
        if (out < 0 || devnull < 0 || dup2(devnull, STDOUT_FILENO) < 0)
            fail("cannot silence the standard output: %s", strerror(errno));
        close(devnull);
    }
    budget_hit = 0;
    t0 = clock();
    if (budget_ms > 0)
        fz_arm_budget(budget_ms);
    status = run_chunk(L, size > 1 ? (const char *)data + 1 : "",
                       size > 1 ? size - 1 : 0, "=input", 0);
    fz_arm_budget(0);
    cpu = (double)(clock() - t0) / CLOCKS_PER_SEC;
    if (out >= 0) {
        fflush(stdout);
        dup2(out, STDOUT_FILENO);
        close(out);
    }
    if (verbose)
        fprintf(stderr, "fuzz: prelude %d caps %d: status %d%s%s (%.3f s)\n",
                C.prelude, C.caps, status, status ? ": " : "",
                status ? C.message : "", cpu);
    if (status != 0 && status != 1 && status != 130)
        fail("unknown status %d", status);
    if (status == 130 && !budget_hit)
        fail("status 130 (interrupted) without an interrupt");
    if (cpu > MAX_CPU_SECONDS)
        fail("the chunk ran %.1f s of CPU: the limits did not stop it", cpu);
    /* The allocator counts more than Lua while a luaL_Buffer's box (which
     * lauxlib allocates through it directly) waits for its collection. */
    sandbox_memory(&used, &peak, &cap);
    if (cap > 0 && peak > cap)
        fail("the Lua heap reached %zu bytes, past the cap of %zu", peak, cap);
    if (used < lua_counted(L))
        fail("the allocator counts %zu bytes, Lua %zu", used, lua_counted(L));
    lua_gc(L, LUA_GCCOLLECT);
    sandbox_memory(&used, &peak, &cap);
    if (used != (counted = lua_counted(L)))
        fail("after a full collection the allocator counts %zu bytes, Lua %zu",
             used, counted);
    if (C.unnamed[0] != '\0') {
        if (!tolerate_unnamed)
            fail("an error does not name its function: %s", C.unnamed);
        tolerated++;
        if (verbose)
            fprintf(stderr, "fuzz: skipped as a known finding "
                            "(AVA_FUZZ_KNOWN=message): %s\n", C.unnamed);
    }
    if ((left = sandbox_close(L)) != 0)
        fail("after lua_close the allocator still counts %zu bytes", left);
    if (home_fd >= 0 && fchdir(home_fd) != 0)
        fail("cannot go back to the first folder: %s", strerror(errno));
    check_folders();
    reset_box();
    return 0;
}
