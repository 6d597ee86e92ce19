/* avashear host program: sandbox mode for untrusted scenarios (issue 6).
 *
 * How it holds, piece by piece (docs/sandbox.md is the user's version):
 *
 * Globals.  The script runs with its own environment table: the safe base
 * functions, string (without dump), table, math, utf8, coroutine, an os
 * with clock, time, date, difftime and an execute that only understands
 * the scenarios' "mkdir -p 'DIR'", load forced to text chunks in that
 * environment, require of the avashear modules that the host loaded
 * before the door closed, collectgarbage without its tuning options, and
 * getmetatable giving a copy for the binding's objects (whose __gc frees
 * their C memory, which the heap cap does not count).
 * Reading io, package, dofile or loadfile raises "sandbox: io is not
 * available"; debug reads as nil, so that the scenarios' idiom
 * `debug and debug.getinfo(...)` falls back as in a Lua without debug.
 *
 * Files.  The avashear modules keep the real io and os (csv.lua and
 * plot.lua capture io.open, io.popen, os.remove and os.rename when they
 * load, init.lua looks io.open up at each call), so the real functions are
 * replaced by checked ones before the modules load.  A check resolves the
 * path against the allowed folders (realpath'd once), refuses '..', walks
 * the folders from the allowed root down with openat(O_NOFOLLOW |
 * O_DIRECTORY) so no symbolic link is ever followed, and opens the last
 * component with openat(O_NOFOLLOW): no window between check and use.
 * io.popen hands the modules a pipe whose output is the refusal and whose
 * exit status is 126, so that plot.lua takes its no-gnuplot path and says
 * why; os.tmpname makes its file inside the writable folder.
 *
 * Memory.  An allocator with a hard cap on the Lua heap (Lua then raises
 * "not enough memory"); the engine's arrays live outside the Lua heap, so
 * RLIMIT_DATA holds the process to what it uses at the start plus the cap
 * plus 16 MiB, and a malloc in the engine fails cleanly instead.
 *
 * Time.  A count hook every 1000 instructions and an ITIMER_PROF timer for
 * CPU seconds (it also fires in C code, where no hook runs; it sets the
 * flag that the engine's loops poll).  Once a limit is hit the hook yields
 * the script's coroutine back to the host when it can (pcall cannot catch
 * a yield), raises the limit's error when it cannot (inside a C call such
 * as a sort comparator or an engine callback), and does so at every later
 * hook; code that still runs 10^7 instructions or 1 CPU second later (a
 * pcall loop inside a C call, a regex in C) ends the process with the
 * limit's message, from the hook or from the timer's signal handler.
 *
 * One sandbox per process: --sandbox makes this process the sandbox and
 * sandbox.run forks a child for it, so the state below is global.
 *
 * In-process (sandbox_new, sandbox_do, sandbox_close: the fuzzer, tests):
 * the same setup, one sandbox at a time, torn down completely by
 * sandbox_close.  It leaves the process alone: no RLIMIT_DATA, no CPU
 * timer, no signal handlers, no fork, no _exit.  The count hook measures
 * the CPU seconds itself (clock()), so C code that never comes back to Lua
 * runs on until the caller raises host_interrupted (the engine's loops poll
 * it).  Inside a C call the hook raises the limit as a memory error, for
 * which Lua calls no message handler (an xpcall handler would run with the
 * hooks off, endlessly); where --sandbox would end the process, it raises
 * it at every instruction from then on. */
#define _XOPEN_SOURCE 700

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <lua.h>
#include <lauxlib.h>
#include <lualib.h>

#include "avashear_lua.h"
#include "host.h"
#include "sandbox.h"

#ifndef PATH_MAX
#define PATH_MAX 4096
#endif
#ifndef NAME_MAX
#define NAME_MAX 255
#endif

#define SB_HOOK_COUNT 1000       /* instructions between two hook calls */
#define SB_GRACE_HOOKS 10000     /* hook calls after a limit before exit */
#define SB_GRACE_INPROCESS 32    /* the same in-process, before the below */
#define SB_GRACE_SECONDS 1       /* CPU seconds after a limit before exit */
#define SB_DATA_SLACK (16u << 20) /* RLIMIT_DATA above start + cap */
#define SB_DEPTH 100             /* nesting of tables in sandbox.run results */

enum { SB_NONE, SB_CPU, SB_COUNT, SB_INTERRUPT }; /* why the run stopped */
enum { SB_READ, SB_WRITE };                       /* access to a path */

static struct {
    /* folders, canonical: roots[0] is writable, the others read-only */
    char *roots[SANDBOX_MAX_READ + 1];
    int nroots;
    char *cwd;
    /* memory */
    size_t used, cap, peak;      /* bytes of Lua heap: now, cap, most */
    int refused;                 /* allocations refused by the cap */
    int inprocess;               /* sandbox_new: no rlimit, timer, signal */
    int refuse;                  /* in-process: growths the hook refuses */
    clock_t started;             /* in-process: the CPU clock at the start */
    /* time */
    double max_seconds;
    long long max_instructions, executed;
    int hook_count;
    lua_State *co;               /* the coroutine that runs the script */
    int tripped;                 /* SB_NONE or why */
    unsigned long after_trip;    /* hook calls since */
    char message[128];           /* the limit's message */
    /* the last resort: bytes written to abort_fd, then _exit(abort_code) */
    int abort_fd, abort_code, child;
    char abort_buf[256];
    size_t abort_len;
} sb;

static volatile sig_atomic_t sb_cpu_expired = 0; /* the CPU timer fired */
static volatile sig_atomic_t sb_final = 0;       /* next SIGPROF: exit */

/* ------------------------------------------------------------------------
** Command-line values.
** ---------------------------------------------------------------------- */

void sandbox_options_init(struct sandbox_options *o)
{
    memset(o, 0, sizeof *o);
    o->dir = NULL;
    o->max_memory = (size_t)256 << 20;
    o->max_seconds = 60;
    o->max_instructions = 0;
}

int sandbox_parse_size(const char *text, size_t *bytes)
{
    char *end;
    double x, unit = 1;
    if (text == NULL || text[0] == '\0' || text[0] == '-')
        return 0;
    errno = 0;
    x = strtod(text, &end);
    if (end == text || errno != 0 || !(x >= 0))
        return 0;
    switch (*end) {
    case 'k': case 'K': unit = 1024.0; end++; break;
    case 'm': case 'M': unit = 1024.0 * 1024; end++; break;
    case 'g': case 'G': unit = 1024.0 * 1024 * 1024; end++; break;
    default: break;
    }
    if (*end != '\0' || x * unit >= (double)SIZE_MAX / 2)
        return 0;
    *bytes = (size_t)(x * unit);
    return 1;
}

int sandbox_parse_seconds(const char *text, double *seconds)
{
    char *end;
    double x;
    if (text == NULL || text[0] == '\0')
        return 0;
    errno = 0;
    x = strtod(text, &end);
    if (end == text || *end != '\0' || errno != 0 || !(x >= 0) || !isfinite(x)
        || x > 1e8)
        return 0;
    *seconds = x;
    return 1;
}

int sandbox_parse_count(const char *text, long long *count)
{
    char *end;
    double x;
    if (text == NULL || text[0] == '\0')
        return 0;
    errno = 0;
    x = strtod(text, &end);
    if (end == text || *end != '\0' || errno != 0 || !(x >= 0) || x > 4e18
        || x != floor(x))
        return 0;
    *count = (long long)x;
    return 1;
}

/* 256M, 1G, 512k or a number of bytes. */
static const char *sb_size_text(lua_State *L, size_t bytes)
{
    if (bytes >= ((size_t)1 << 30) && bytes % ((size_t)1 << 30) == 0)
        return lua_pushfstring(L, "%IG", (lua_Integer)(bytes >> 30));
    if (bytes >= ((size_t)1 << 20) && bytes % ((size_t)1 << 20) == 0)
        return lua_pushfstring(L, "%IM", (lua_Integer)(bytes >> 20));
    if (bytes >= 1024 && bytes % 1024 == 0)
        return lua_pushfstring(L, "%Ik", (lua_Integer)(bytes >> 10));
    return lua_pushfstring(L, "%I bytes", (lua_Integer)bytes);
}

/* ------------------------------------------------------------------------
** Memory: the allocator and the process limit.
** ---------------------------------------------------------------------- */

/* In Lua 5.4, osize is the kind of object when ptr is NULL, not a size. */
static void *sb_alloc(void *ud, void *ptr, size_t osize, size_t nsize)
{
    void *p;
    (void)ud;
    if (ptr == NULL)
        osize = 0;
    if (nsize == 0) {
        free(ptr);
        sb.used -= osize;
        return NULL;
    }
    if (nsize > osize && sb.refuse > 0) { /* the hook's memory error */
        sb.refuse--;
        return NULL;
    }
    if (nsize > osize && sb.cap > 0
        && (nsize - osize > sb.cap || sb.used + (nsize - osize) > sb.cap)) {
        sb.refused++;
        return NULL; /* Lua collects and tries again, then raises */
    }
    p = realloc(ptr, nsize);
    if (p == NULL) {
        if (nsize <= osize) { /* Lua assumes that shrinking never fails */
            sb.used -= osize - nsize;
            return ptr;
        }
        sb.refused++;
        return NULL;
    }
    sb.used = sb.used - osize + nsize;
    if (sb.used > sb.peak)
        sb.peak = sb.used;
    return p;
}

/* The engine allocates its arrays with malloc, outside the Lua heap: the
 * process data limit catches them (not under AddressSanitizer, whose
 * shadow memory would count). */
#if defined(__SANITIZE_ADDRESS__)
#define SB_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)   /* clang spells it this way */
#define SB_ASAN 1
#endif
#endif

static void sb_limit_data(size_t cap)
{
#if defined(SB_ASAN)
    (void)cap;
#else
    unsigned long size, resident, shared, text, lib, data;
    struct rlimit rl;
    FILE *f;
    if (cap == 0 || (f = fopen("/proc/self/statm", "r")) == NULL)
        return;
    if (fscanf(f, "%lu %lu %lu %lu %lu %lu", &size, &resident, &shared, &text,
               &lib, &data) == 6
        && getrlimit(RLIMIT_DATA, &rl) == 0) {
        double want = (double)data * (double)sysconf(_SC_PAGESIZE)
                      + (double)cap + (double)SB_DATA_SLACK;
        if (rl.rlim_cur == RLIM_INFINITY || want < (double)rl.rlim_cur) {
            rl.rlim_cur = (rlim_t)want;
            setrlimit(RLIMIT_DATA, &rl);
        }
    }
    fclose(f);
#endif
}

/* ------------------------------------------------------------------------
** Time: the count hook, the CPU timer, Ctrl-C and the last resort.
** ---------------------------------------------------------------------- */

static void sb_write_all(int fd, const char *p, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return;
        p += w;
        n -= (size_t)w;
    }
}

/* The record a child writes to its parent: kind, 8-byte length, bytes. */
static size_t sb_record_header(char *out, char kind, uint64_t len)
{
    out[0] = kind;
    memcpy(out + 1, &len, sizeof len);
    return 1 + sizeof len;
}

/* What the last resort writes: "avashear: msg\n" on stderr in --sandbox,
 * an error record for the parent in a child of sandbox.run. */
static void sb_set_abort(const char *msg, int code)
{
    size_t n = strlen(msg);
    if (n > sizeof sb.abort_buf - 32)
        n = sizeof sb.abort_buf - 32;
    if (sb.child) {
        sb.abort_len = sb_record_header(sb.abort_buf, 'E', (uint64_t)n);
        memcpy(sb.abort_buf + sb.abort_len, msg, n);
        sb.abort_len += n;
        sb.abort_code = 0;
    }
    else {
        int w = snprintf(sb.abort_buf, sizeof sb.abort_buf, "%s: %.*s\n",
                         host_progname ? host_progname : "avashear", (int)n,
                         msg);
        sb.abort_len = w > 0 ? (size_t)w : 0;
        sb.abort_code = code;
    }
}

/* Async-signal-safe. */
static void sb_abort_now(void)
{
    if (sb.abort_fd >= 0)
        sb_write_all(sb.abort_fd, sb.abort_buf, sb.abort_len);
    _exit(sb.abort_code);
}

static void sb_timer(double first, double every)
{
    struct itimerval t;
    memset(&t, 0, sizeof t);
    t.it_value.tv_sec = (time_t)first;
    t.it_value.tv_usec = (suseconds_t)((first - floor(first)) * 1e6);
    t.it_interval.tv_sec = (time_t)every;
    t.it_interval.tv_usec = (suseconds_t)((every - floor(every)) * 1e6);
    if (first > 0 && t.it_value.tv_sec == 0 && t.it_value.tv_usec == 0)
        t.it_value.tv_usec = 1;
    setitimer(ITIMER_PROF, &t, NULL);
}

static void sb_on_sigprof(int sig)
{
    (void)sig;
    if (sb_final)
        sb_abort_now();
    sb_cpu_expired = 1;
    sb_final = 1;
    host_interrupted = 1; /* the engine's loops poll it */
}

static void sb_on_sigint(int sig)
{
    host_interrupted = 1;
    signal(sig, SIG_DFL); /* a second Ctrl-C ends the program */
}

static void sb_trip(int why)
{
    int code = why == SB_INTERRUPT ? 130 : 1;
    sb.tripped = why;
    host_interrupted = 1; /* a long ava.solve stops too */
    if (why == SB_CPU)
        snprintf(sb.message, sizeof sb.message,
                 "sandbox: CPU limit of %g s exceeded", sb.max_seconds);
    else if (why == SB_COUNT)
        snprintf(sb.message, sizeof sb.message,
                 "sandbox: instruction limit of %lld exceeded",
                 sb.max_instructions);
    else
        snprintf(sb.message, sizeof sb.message, "interrupted!");
    if (!sb_final && !sb.inprocess) { /* the timer prepared its message */
        sb_set_abort(sb.message, code);
        sb_final = 1;
        sb_timer(SB_GRACE_SECONDS, SB_GRACE_SECONDS);
    }
}

/* Every SB_HOOK_COUNT instructions, in every coroutine of the state. */
static void sb_hook(lua_State *L, lua_Debug *ar)
{
    (void)ar;
    sb.refuse = 0;
    sb.executed += sb.hook_count;
    if (sb.tripped == SB_NONE) {
        if (sb_cpu_expired)
            sb_trip(SB_CPU);
        else if (sb.inprocess && sb.max_seconds > 0
                 && (double)(clock() - sb.started) / CLOCKS_PER_SEC
                        >= sb.max_seconds)
            sb_trip(SB_CPU);
        else if (sb.max_instructions > 0
                 && sb.executed >= sb.max_instructions)
            sb_trip(SB_COUNT);
        else if (host_interrupted)
            sb_trip(SB_INTERRUPT);
        else
            return;
    }
    if (++sb.after_trip > (sb.inprocess ? SB_GRACE_INPROCESS
                                        : SB_GRACE_HOOKS)) { /* caught */
        if (!sb.inprocess) {
            fflush(stdout);
            sb_abort_now();
        }
        /* no process to end: every instruction of this thread raises, so
         * each pcall that catches it meets it again at its next one */
        lua_sethook(L, sb_hook, LUA_MASKCOUNT, 1);
    }
    if (lua_isyieldable(L)) { /* coroutines of the script too */
        lua_yield(L, 0); /* to the host: no pcall sees it */
        return;
    }
    if (sb.inprocess) {
        /* An error raised here calls xpcall's message handler with the
         * hooks still off: --sandbox ends an endless one by its timer.
         * Lua calls no handler for a memory error: fail the allocation
         * and its retry after the emergency collection. */
        sb.refuse = 2;
        lua_newuserdatauv(L, 1, 0);
        sb.refuse = 0;
    }
    lua_pushstring(L, sb.message);
    lua_error(L);
}

/* ------------------------------------------------------------------------
** Paths.
** ---------------------------------------------------------------------- */

/* Scratch space of sb_resolve (no recursion, one thread). */
static char sb_abs[2 * PATH_MAX + 2], sb_canon[2 * PATH_MAX + 2];
static size_t sb_abs_end[PATH_MAX + 2], sb_canon_end[PATH_MAX + 2];
static size_t sb_canon_start[PATH_MAX + 2];

struct sb_target {
    int dirfd;                 /* the folder that holds name */
    char name[NAME_MAX + 1];   /* the last component */
};

/* Pushes "sandbox: cannot VERB 'PATH': WHY" (WHY is on the top, replaced). */
static void sb_refusal(lua_State *L, const char *verb, const char *path)
{
    lua_pushfstring(L, "sandbox: cannot %s '%s': %s", verb, path,
                    lua_tostring(L, -1));
    lua_remove(L, -2);
}

/* Pushes the message of an operating-system failure, as io.open words it. */
static void sb_oserror(lua_State *L, const char *path, int e)
{
    lua_pushfstring(L, "%s: %s", path, strerror(e));
}

/* Pushes component i as the user wrote it (or its absolute spelling). */
static void sb_shown(lua_State *L, const char *path, size_t ustart, int i)
{
    if (sb_abs_end[i] > ustart)
        lua_pushlstring(L, path, sb_abs_end[i] - ustart);
    else
        lua_pushlstring(L, sb_canon, sb_canon_end[i]);
}

static void sb_symlink(lua_State *L, const char *verb, const char *path,
                       size_t ustart, int i)
{
    sb_shown(L, path, ustart, i);
    lua_pushfstring(L, "'%s' is a symbolic link", lua_tostring(L, -1));
    lua_remove(L, -2);
    sb_refusal(L, verb, path);
}

static void sb_outside(lua_State *L, const char *verb, const char *path,
                       int access)
{
    int i, n = access == SB_WRITE ? 1 : sb.nroots;
    luaL_Buffer b;
    luaL_buffinit(L, &b);
    luaL_addstring(&b, n > 1 ? "outside the allowed folders "
                             : "outside the allowed folder ");
    for (i = 0; i < n; i++) {
        if (i > 0)
            luaL_addstring(&b, ", ");
        luaL_addstring(&b, sb.roots[i]);
    }
    luaL_pushresult(&b);
    sb_refusal(L, verb, path);
}

static int sb_component(int i, char *out)
{
    size_t len = sb_canon_end[i] - sb_canon_start[i];
    if (len > NAME_MAX)
        return ENAMETOOLONG;
    memcpy(out, sb_canon + sb_canon_start[i], len);
    out[len] = '\0';
    return 0;
}

/* Resolves path for verb: fills t (the caller closes t->dirfd) and returns
 * 0, or pushes the message, sets *err (EACCES for a refusal) and returns
 * -1.  With mkdirs, missing folders on the way are created. */
static int sb_resolve(lua_State *L, const char *verb, const char *path,
                      size_t len, int access, int mkdirs,
                      struct sb_target *t, int *err)
{
    size_t ulen = strlen(path), ustart, i, abslen, canonlen = 0;
    int n = 0, k, r, rc = 0, fd, root = -1;
    *err = EACCES;
    t->dirfd = -1;
    if (ulen != len) {
        lua_pushliteral(L, "the name holds a NUL byte");
        sb_refusal(L, verb, path);
        return -1;
    }
    if (ulen == 0) {
        lua_pushliteral(L, "the name is empty");
        sb_refusal(L, verb, path);
        return -1;
    }
    if (ulen > PATH_MAX) {
        *err = ENAMETOOLONG;
        sb_oserror(L, path, ENAMETOOLONG);
        return -1;
    }
    for (i = 0; i < ulen;) { /* '..' anywhere, before anything else */
        size_t e = i + strcspn(path + i, "/");
        if (e - i == 2 && path[i] == '.' && path[i + 1] == '.') {
            lua_pushliteral(L, "'..' is not allowed");
            sb_refusal(L, verb, path);
            return -1;
        }
        i = e + 1;
    }
    if (path[0] == '/') {
        memcpy(sb_abs, path, ulen + 1);
        ustart = 0;
    }
    else {
        size_t cl = strlen(sb.cwd);
        memcpy(sb_abs, sb.cwd, cl);
        sb_abs[cl] = '/';
        memcpy(sb_abs + cl + 1, path, ulen + 1);
        ustart = cl + 1;
    }
    abslen = strlen(sb_abs);
    /* components, without empty ones and '.' */
    for (i = 0; i < abslen;) {
        size_t e = i + strcspn(sb_abs + i, "/");
        if (e > i && !(e - i == 1 && sb_abs[i] == '.')) {
            sb_canon[canonlen++] = '/';
            sb_canon_start[n] = canonlen;
            memcpy(sb_canon + canonlen, sb_abs + i, e - i);
            canonlen += e - i;
            sb_canon_end[n] = canonlen;
            sb_abs_end[n] = e;
            n++;
        }
        i = e + 1;
    }
    sb_canon[canonlen] = '\0';
    /* the allowed root that holds it */
    for (r = 0; r < (access == SB_WRITE ? 1 : sb.nroots) && root < 0; r++) {
        const char *p = sb.roots[r];
        size_t pl = strlen(p);
        if (strcmp(p, "/") == 0)
            root = r, rc = 0;
        else if (strncmp(sb_canon, p, pl) == 0
                 && (sb_canon[pl] == '/' || sb_canon[pl] == '\0')) {
            root = r;
            for (rc = 0, i = 0; i < pl; i++)
                rc += p[i] == '/';
        }
    }
    if (root < 0) {
        sb_outside(L, verb, path, access);
        return -1;
    }
    if (n == rc) {
        lua_pushliteral(L, "it is an allowed folder itself");
        sb_refusal(L, verb, path);
        return -1;
    }
    fd = open(sb.roots[root], O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) {
        *err = errno;
        sb_oserror(L, path, *err);
        return -1;
    }
    for (k = rc; k < n; k++) {
        struct stat st;
        int e = sb_component(k, t->name), nfd;
        if (e != 0) {
            close(fd);
            *err = e;
            sb_oserror(L, path, e);
            return -1;
        }
        if (fstatat(fd, t->name, &st, AT_SYMLINK_NOFOLLOW) == 0
            && S_ISLNK(st.st_mode)) {
            close(fd);
            sb_symlink(L, verb, path, ustart, k);
            return -1;
        }
        if (k == n - 1)
            break;
        nfd = openat(fd, t->name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW
                                  | O_CLOEXEC);
        if (nfd < 0 && errno == ENOENT && mkdirs
            && (mkdirat(fd, t->name, 0777) == 0 || errno == EEXIST))
            nfd = openat(fd, t->name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW
                                      | O_CLOEXEC);
        if (nfd < 0) {
            e = errno;
            if (fstatat(fd, t->name, &st, AT_SYMLINK_NOFOLLOW) == 0
                && S_ISLNK(st.st_mode)) { /* it changed under our feet */
                close(fd);
                sb_symlink(L, verb, path, ustart, k);
                return -1;
            }
            close(fd);
            *err = e;
            sb_oserror(L, path, e);
            return -1;
        }
        close(fd);
        fd = nfd;
    }
    t->dirfd = fd;
    return 0;
}

/* Pushes fail below the message on the top, and errno: 3 results. */
static int sb_fail(lua_State *L, int err)
{
    luaL_pushfail(L);
    lua_insert(L, -2);
    lua_pushinteger(L, err);
    return 3;
}

/* ------------------------------------------------------------------------
** io and os as the avashear modules see them.
** ---------------------------------------------------------------------- */

static int sb_fclose(lua_State *L)
{
    luaL_Stream *p = (luaL_Stream *)luaL_checkudata(L, 1, LUA_FILEHANDLE);
    int res = fclose(p->f);
    return luaL_fileresult(L, res == 0, NULL);
}

/* As liolib's l_checkmode: [rwa]%+?b* */
static int sb_checkmode(const char *mode)
{
    return *mode != '\0' && strchr("rwa", *(mode++)) != NULL
           && (*mode != '+' || ((void)(++mode), 1))
           && strspn(mode, "b") == strlen(mode);
}

/* Opens path checked; pushes the file, or the message (returns the errno,
 * 0 on success).  The userdata exists before the descriptor, so that a
 * memory error cannot leak it. */
static int sb_open(lua_State *L, const char *path, size_t len,
                   const char *mode)
{
    luaL_Stream *p;
    struct sb_target t;
    struct stat st;
    int plus = mode[1] == '+', write = mode[0] != 'r' || plus;
    int flags, fd, err;
    const char *verb = write ? "write" : "read", *why = NULL;
    switch (mode[0]) {
    case 'r': flags = plus ? O_RDWR : O_RDONLY; break;
    case 'w': flags = (plus ? O_RDWR : O_WRONLY) | O_CREAT | O_TRUNC; break;
    default: flags = (plus ? O_RDWR : O_WRONLY) | O_CREAT | O_APPEND; break;
    }
    p = (luaL_Stream *)lua_newuserdatauv(L, sizeof(luaL_Stream), 0);
    p->closef = NULL; /* closed until it is open */
    luaL_setmetatable(L, LUA_FILEHANDLE);
    if (sb_resolve(L, verb, path, len, write ? SB_WRITE : SB_READ, 0, &t,
                   &err) != 0) {
        lua_remove(L, -2);
        return err;
    }
    if (fstatat(t.dirfd, t.name, &st, AT_SYMLINK_NOFOLLOW) == 0) {
        if (!S_ISREG(st.st_mode))
            why = "not a regular file";
        else if (write && st.st_nlink > 1)
            why = "it has other hard links";
    }
    if (why != NULL) {
        close(t.dirfd);
        lua_pop(L, 1);
        lua_pushstring(L, why);
        sb_refusal(L, verb, path);
        return EACCES;
    }
    /* O_NONBLOCK: a FIFO put there cannot hang the open */
    fd = openat(t.dirfd, t.name, flags | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK,
                0666);
    err = errno;
    close(t.dirfd);
    if (fd < 0) {
        lua_pop(L, 1);
        if (err == ELOOP) { /* a symbolic link appeared since the check */
            lua_pushliteral(L, "it is a symbolic link");
            sb_refusal(L, verb, path);
            return EACCES;
        }
        sb_oserror(L, path, err);
        return err;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        lua_pop(L, 1);
        lua_pushliteral(L, "not a regular file");
        sb_refusal(L, verb, path);
        return EACCES;
    }
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    if ((p->f = fdopen(fd, mode)) == NULL) {
        err = errno;
        close(fd);
        lua_pop(L, 1);
        sb_oserror(L, path, err);
        return err;
    }
    p->closef = sb_fclose;
    return 0;
}

static int sb_io_open(lua_State *L)
{
    size_t len;
    const char *path = luaL_checklstring(L, 1, &len);
    const char *mode = luaL_optstring(L, 2, "r");
    int err;
    luaL_argcheck(L, sb_checkmode(mode), 2, "invalid mode");
    err = sb_open(L, path, len, mode);
    return err == 0 ? 1 : sb_fail(L, err);
}

/* io.lines(name, ...): the file's lines, the file closed with the loop. */
static int sb_io_lines(lua_State *L)
{
    size_t len;
    const char *path;
    int n = lua_gettop(L);
    if (lua_isnoneornil(L, 1)) { /* standard input: the real io.lines */
        lua_pushvalue(L, lua_upvalueindex(1));
        lua_insert(L, 1);
        lua_call(L, n, LUA_MULTRET);
        return lua_gettop(L);
    }
    path = luaL_checklstring(L, 1, &len);
    if (sb_open(L, path, len, "r") != 0)
        return lua_error(L);
    lua_replace(L, 1);       /* file, formats... */
    lua_getfield(L, 1, "lines");
    lua_insert(L, 2);        /* file, lines, formats... */
    lua_pushvalue(L, 1);
    lua_insert(L, 3);        /* file, lines, file, formats... */
    lua_call(L, n, 1);       /* file:lines(formats...) */
    lua_pushnil(L);
    lua_pushnil(L);
    lua_pushvalue(L, 1);     /* the file, closed when the loop ends */
    return 4;
}

/* io.input(name), io.output(name): opened checked, then handed over. */
static int sb_io_redirect(lua_State *L, const char *mode)
{
    if (lua_type(L, 1) == LUA_TSTRING) {
        size_t len;
        const char *path = lua_tolstring(L, 1, &len);
        if (sb_open(L, path, len, mode) != 0)
            return lua_error(L);
        lua_replace(L, 1);
    }
    lua_pushvalue(L, lua_upvalueindex(1));
    lua_insert(L, 1);
    lua_call(L, lua_gettop(L) - 1, 1);
    return 1;
}

static int sb_io_input(lua_State *L) { return sb_io_redirect(L, "r"); }
static int sb_io_output(lua_State *L) { return sb_io_redirect(L, "w"); }

static int sb_io_tmpfile(lua_State *L)
{
    lua_pushliteral(L, "sandbox: io.tmpfile is not available");
    return sb_fail(L, EACCES);
}

static int sb_os_remove(lua_State *L)
{
    size_t len;
    const char *path = luaL_checklstring(L, 1, &len);
    struct sb_target t;
    int err, ok;
    if (sb_resolve(L, "remove", path, len, SB_WRITE, 0, &t, &err) != 0)
        return sb_fail(L, err);
    ok = unlinkat(t.dirfd, t.name, 0) == 0;
    if (!ok && (errno == EISDIR || errno == EPERM))
        ok = unlinkat(t.dirfd, t.name, AT_REMOVEDIR) == 0;
    err = errno;
    close(t.dirfd);
    errno = err;
    return luaL_fileresult(L, ok, path);
}

static int sb_os_rename(lua_State *L)
{
    size_t len1, len2;
    const char *from = luaL_checklstring(L, 1, &len1);
    const char *to = luaL_checklstring(L, 2, &len2);
    struct sb_target a, b;
    int err, ok;
    if (sb_resolve(L, "rename", from, len1, SB_WRITE, 0, &a, &err) != 0)
        return sb_fail(L, err);
    if (sb_resolve(L, "rename to", to, len2, SB_WRITE, 0, &b, &err) != 0) {
        close(a.dirfd);
        return sb_fail(L, err);
    }
    ok = renameat(a.dirfd, a.name, b.dirfd, b.name) == 0;
    err = errno;
    close(a.dirfd);
    close(b.dirfd);
    errno = err;
    return luaL_fileresult(L, ok, NULL);
}

/* A fresh empty file in the writable folder (plot.lua's terminal plot). */
static int sb_os_tmpname(lua_State *L)
{
    const char *name = lua_pushfstring(L, "%s/.lua_XXXXXX", sb.roots[0]);
    char *buf = (char *)lua_newuserdatauv(L, strlen(name) + 1, 0);
    int fd;
    strcpy(buf, name);
    fd = mkstemp(buf);
    if (fd < 0)
        return luaL_error(L, "unable to generate a unique filename");
    close(fd);
    lua_pushstring(L, buf);
    return 1;
}

/* mkdir -p, checked: every folder on the way below the allowed one. */
static int sb_mkdirs(lua_State *L, const char *path, size_t len)
{
    struct sb_target t;
    struct stat st;
    int err;
    if (sb_resolve(L, "create folder", path, len, SB_WRITE, 1, &t, &err) != 0)
        return -1;
    if (mkdirat(t.dirfd, t.name, 0777) != 0
        && !(errno == EEXIST
             && fstatat(t.dirfd, t.name, &st, AT_SYMLINK_NOFOLLOW) == 0
             && S_ISDIR(st.st_mode))) {
        err = errno == EEXIST ? ENOTDIR : errno;
        close(t.dirfd);
        sb_oserror(L, path, err);
        return -1;
    }
    close(t.dirfd);
    return 0;
}

/* The scenarios' os.execute("mkdir -p '" .. out:gsub("'", "'\\''") .. "'"):
 * the folder is read back from the shell quoting, as sh would. */
static int sb_mkdir_command(lua_State *L, const char *cmd)
{
    static const char prefix[] = "mkdir -p ";
    luaL_Buffer b;
    const char *p = cmd + sizeof prefix - 1;
    if (strncmp(cmd, prefix, sizeof prefix - 1) != 0 || *p == '\0')
        return 0;
    luaL_buffinit(L, &b);
    while (*p != '\0') {
        if (*p == '\'') { /* a quoted part, up to the next quote */
            const char *q = strchr(p + 1, '\'');
            if (q == NULL)
                return lua_pop(L, 1), 0;
            luaL_addlstring(&b, p + 1, (size_t)(q - p - 1));
            p = q + 1;
        }
        else if (p[0] == '\\' && p[1] == '\'') {
            luaL_addchar(&b, '\'');
            p += 2;
        }
        else if (strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                        "0123456789_-./+,=", *p) != NULL)
            luaL_addchar(&b, *p++);
        else
            return luaL_pushresult(&b), lua_pop(L, 1), 0;
    }
    luaL_pushresult(&b);
    return 1;
}

static int sb_os_execute(lua_State *L)
{
    const char *cmd = luaL_optstring(L, 1, NULL);
    size_t len;
    const char *dir;
    if (cmd == NULL) { /* "is there a shell?" */
        lua_pushboolean(L, 0);
        return 1;
    }
    if (!sb_mkdir_command(L, cmd))
        return luaL_error(L, "sandbox: os.execute is not available (programs "
                             "cannot be run; only mkdir -p 'FOLDER' is done)");
    dir = lua_tolstring(L, -1, &len);
    if (sb_mkdirs(L, dir, len) != 0)
        return lua_error(L);
    lua_pushboolean(L, 1);
    lua_pushliteral(L, "exit");
    lua_pushinteger(L, 0);
    return 3;
}

/* io.popen for the modules: a pipe that says why, exit status 126. */
static const char sb_pipe_code[] =
    "local message, setmetatable = ...\n"
    "local Pipe = { __name = 'sandbox.pipe' }\n"
    "Pipe.__index = Pipe\n"
    "function Pipe.read(self)\n"
    "  if self.done then return nil end\n"
    "  self.done = true\n"
    "  return message\n"
    "end\n"
    "function Pipe.lines(self) return function() return Pipe.read(self) end end\n"
    "function Pipe.write() return nil, message end\n"
    "function Pipe.seek() return nil, message end\n"
    "function Pipe.flush(self) return self end\n"
    "function Pipe.setvbuf() return true end\n"
    "function Pipe.close() return nil, 'exit', 126 end\n"
    "function Pipe.__tostring() return 'file (refused by the sandbox)' end\n"
    "return function() return setmetatable({}, Pipe) end\n";

static void sb_replace_io_os(lua_State *L)
{
    int io, os;
    lua_getglobal(L, "io");
    io = lua_gettop(L);
    lua_pushcfunction(L, sb_io_open);
    lua_setfield(L, io, "open");
    lua_getfield(L, io, "lines");
    lua_pushcclosure(L, sb_io_lines, 1);
    lua_setfield(L, io, "lines");
    lua_getfield(L, io, "input");
    lua_pushcclosure(L, sb_io_input, 1);
    lua_setfield(L, io, "input");
    lua_getfield(L, io, "output");
    lua_pushcclosure(L, sb_io_output, 1);
    lua_setfield(L, io, "output");
    lua_pushcfunction(L, sb_io_tmpfile);
    lua_setfield(L, io, "tmpfile");
    if (luaL_loadbufferx(L, sb_pipe_code, sizeof sb_pipe_code - 1,
                         "=sandbox", "t") != LUA_OK)
        lua_error(L);
    lua_pushliteral(L, "sandbox: io.popen is not available (programs cannot "
                       "be run)");
    lua_getglobal(L, "setmetatable");
    lua_call(L, 2, 1);
    lua_setfield(L, io, "popen");
    lua_getglobal(L, "os");
    os = lua_gettop(L);
    lua_pushcfunction(L, sb_os_remove);
    lua_setfield(L, os, "remove");
    lua_pushcfunction(L, sb_os_rename);
    lua_setfield(L, os, "rename");
    lua_pushcfunction(L, sb_os_tmpname);
    lua_setfield(L, os, "tmpname");
    lua_pushcfunction(L, sb_os_execute);
    lua_setfield(L, os, "execute");
    lua_pushnil(L);
    lua_setfield(L, os, "exit");
    lua_pushnil(L);
    lua_setfield(L, os, "setlocale");
    lua_settop(L, io - 1);
}

/* ------------------------------------------------------------------------
** The script's globals.
** ---------------------------------------------------------------------- */

/* __index of a table whose missing names in the list upvalue raise
 * "sandbox: PREFIXNAME is not available" at the caller's line. */
static int sb_refuse_index(lua_State *L)
{
    if (lua_type(L, 2) == LUA_TSTRING) {
        lua_pushvalue(L, 2);
        if (lua_rawget(L, lua_upvalueindex(1)) != LUA_TNIL) {
            luaL_where(L, 1);
            lua_pushfstring(L, "sandbox: %s%s is not available",
                            lua_tostring(L, lua_upvalueindex(2)),
                            lua_tostring(L, 2));
            lua_concat(L, 2);
            return lua_error(L);
        }
    }
    return 0;
}

/* Gives the table on the top a metatable that refuses names. */
static void sb_refuse(lua_State *L, const char *prefix,
                      const char *const *names)
{
    lua_createtable(L, 0, 2);
    lua_newtable(L);
    for (; *names != NULL; names++) {
        lua_pushboolean(L, 1);
        lua_setfield(L, -2, *names);
    }
    lua_pushstring(L, prefix);
    lua_pushcclosure(L, sb_refuse_index, 2);
    lua_setfield(L, -2, "__index");
    lua_pushboolean(L, 0);
    lua_setfield(L, -2, "__metatable");
    lua_setmetatable(L, -2);
}

/* load(chunk [, name [, mode [, env]]]): text only, in the sandbox's env. */
static int sb_load(lua_State *L)
{
    int n = lua_gettop(L);
    const char *msg;
    lua_settop(L, 4);
    lua_pushvalue(L, lua_upvalueindex(1)); /* the real load */
    lua_pushvalue(L, 1);
    lua_pushvalue(L, 2);
    lua_pushliteral(L, "t");
    if (n >= 4)
        lua_pushvalue(L, 4);
    else
        lua_pushvalue(L, lua_upvalueindex(2));
    lua_call(L, 4, 2);
    if (lua_isnil(L, -2) && (msg = lua_tostring(L, -1)) != NULL
        && strstr(msg, "attempt to load a binary chunk") != NULL) {
        lua_pop(L, 1);
        lua_pushliteral(L, "sandbox: load: binary chunks are not allowed "
                           "(text only)");
    }
    return 2;
}

/* require(name): the avashear modules the host loaded, and the standard
 * libraries the script has anyway. */
static int sb_require(lua_State *L)
{
    static const char *const libs[] = {"string", "table", "math", "utf8",
                                       "coroutine", NULL};
    const char *name = luaL_checkstring(L, 1);
    int i, ok = strcmp(name, "avashear") == 0
                || strncmp(name, "avashear.", 9) == 0;
    if (strcmp(name, "os") == 0) {
        lua_pushvalue(L, lua_upvalueindex(2));
        return 1;
    }
    for (i = 0; libs[i] != NULL; i++)
        ok = ok || strcmp(name, libs[i]) == 0;
    if (!ok)
        return luaL_error(L, "sandbox: require '%s': only the avashear "
                             "modules can be required", name);
    if (lua_getfield(L, lua_upvalueindex(1), name) == LUA_TNIL)
        return luaL_error(L, "sandbox: require '%s': no such avashear module "
                             "(the sandbox loads no new code)", name);
    return 1;
}

static int sb_collectgarbage(lua_State *L)
{
    static const char *const allowed[] = {"collect", "count", "step",
                                          "isrunning", NULL};
    const char *opt = luaL_optstring(L, 1, "collect");
    int i;
    for (i = 0; allowed[i] != NULL; i++)
        if (strcmp(opt, allowed[i]) == 0) {
            lua_pushvalue(L, lua_upvalueindex(1));
            lua_insert(L, 1);
            lua_call(L, lua_gettop(L) - 1, LUA_MULTRET);
            return lua_gettop(L);
        }
    return luaL_error(L, "sandbox: collectgarbage('%s') is not allowed (only "
                         "'collect', 'count', 'step' and 'isrunning')", opt);
}

/* getmetatable(v) as the base library's, but a userdata (an object of the
 * binding: its __gc frees the C memory behind it, outside the Lua heap)
 * gives a copy of its metatable, one per type (the upvalue), so that its
 * metamethods cannot be replaced or removed. */
static int sb_getmetatable(lua_State *L)
{
    luaL_checkany(L, 1);
    lua_settop(L, 1);
    if (!lua_getmetatable(L, 1)) {
        lua_pushnil(L);
        return 1;
    }
    if (luaL_getmetafield(L, 1, "__metatable") != LUA_TNIL)
        return 1; /* its protection, as getmetatable answers */
    if (lua_type(L, 1) != LUA_TUSERDATA)
        return 1;
    lua_pushvalue(L, 2);
    if (lua_rawget(L, lua_upvalueindex(1)) == LUA_TTABLE)
        return 1;
    lua_pop(L, 1);
    lua_newtable(L); /* 3 */
    lua_pushnil(L);
    while (lua_next(L, 2) != 0) {
        lua_pushvalue(L, -2);
        lua_insert(L, -2);
        lua_rawset(L, 3);
    }
    lua_pushvalue(L, 2);
    lua_pushvalue(L, 3);
    lua_rawset(L, lua_upvalueindex(1));
    return 1;
}

/* Builds the environment of untrusted code and leaves it on the top. */
static void sb_newenv(lua_State *L, int realload, int realgc)
{
    static const char *const base[] = {
        "assert", "error", "getmetatable", "ipairs", "next", "pairs",
        "pcall", "print", "rawequal", "rawget", "rawlen", "rawset", "select",
        "setmetatable", "tonumber", "tostring", "type", "xpcall", "warn",
        "_VERSION", "string", "table", "math", "utf8", "coroutine", NULL};
    static const char *const osnames[] = {"clock", "time", "date", "difftime",
                                          NULL};
    static const char *const noglobal[] = {"io", "package", "dofile",
                                           "loadfile", NULL};
    static const char *const noos[] = {"exit", "getenv", "remove", "rename",
                                       "setlocale", "tmpname", NULL};
    int env, os, i;
    lua_createtable(L, 0, 32);
    env = lua_gettop(L);
    for (i = 0; base[i] != NULL; i++) {
        lua_getglobal(L, base[i]);
        lua_setfield(L, env, base[i]);
    }
    lua_pushvalue(L, env);
    lua_setfield(L, env, "_G");
    lua_newtable(L);
    lua_pushcclosure(L, sb_getmetatable, 1);
    lua_setfield(L, env, "getmetatable");
    lua_createtable(L, 0, 8);
    os = lua_gettop(L);
    lua_getglobal(L, "os");
    for (i = 0; osnames[i] != NULL; i++) {
        lua_getfield(L, -1, osnames[i]);
        lua_setfield(L, os, osnames[i]);
    }
    lua_pop(L, 1);
    lua_pushcfunction(L, sb_os_execute);
    lua_setfield(L, os, "execute");
    sb_refuse(L, "os.", noos);
    lua_setfield(L, env, "os");
    lua_pushvalue(L, realload);
    lua_pushvalue(L, env);
    lua_pushcclosure(L, sb_load, 2);
    lua_setfield(L, env, "load");
    luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_LOADED_TABLE);
    lua_getfield(L, env, "os");
    lua_pushcclosure(L, sb_require, 2);
    lua_setfield(L, env, "require");
    lua_pushvalue(L, realgc);
    lua_pushcclosure(L, sb_collectgarbage, 1);
    lua_setfield(L, env, "collectgarbage");
    sb_refuse(L, "", noglobal);
}

/* ------------------------------------------------------------------------
** Setting up a state.
** ---------------------------------------------------------------------- */

static char *sb_folder(lua_State *L, const char *dir, int writable)
{
    char *real = realpath(dir, NULL);
    struct stat st;
    const char *home = getenv("HOME");
    char *rhome;
    if (real == NULL)
        luaL_error(L, "sandbox: cannot use the folder '%s': %s", dir,
                   strerror(errno));
    if (stat(real, &st) != 0 || !S_ISDIR(st.st_mode)) {
        lua_pushfstring(L, "sandbox: cannot use the folder '%s': not a "
                           "folder", dir);
        free(real);
        lua_error(L);
    }
    if (!writable)
        return real;
    if (strcmp(real, "/") == 0) {
        free(real);
        luaL_error(L, "sandbox: refusing to allow writes everywhere below /; "
                      "choose a folder for the results (--sandbox-dir DIR, "
                      "or dir = in sandbox.run)");
    }
    rhome = home != NULL && home[0] != '\0' ? realpath(home, NULL) : NULL;
    if (rhome != NULL && strcmp(rhome, real) == 0) {
        lua_pushfstring(L, "sandbox: refusing to allow writes in your home "
                           "folder %s; choose a folder for the results "
                           "(--sandbox-dir DIR, or dir = in sandbox.run)",
                        real);
        free(real);
        free(rhome);
        lua_error(L);
    }
    free(rhome);
    return real;
}

/* Makes L, a fresh state, the sandbox and pushes the environment for the
 * untrusted chunk.  abort_fd: where the last resort writes (2, or the pipe
 * to the parent in a child). */
static void sb_setup(lua_State *L, const struct sandbox_options *o, int noenv,
                     int child, int abort_fd)
{
    int i, top, realload, realgc;
    char cwd[PATH_MAX];
    /* the allocator first, so that everything below counts */
    sb.used = (size_t)lua_gc(L, LUA_GCCOUNT) * 1024
              + (size_t)lua_gc(L, LUA_GCCOUNTB);
    sb.cap = o->max_memory;
    if (sb.cap > 0 && sb.cap < sb.used + ((size_t)1 << 20))
        luaL_error(L, "sandbox: a memory limit of %I bytes is too small "
                      "(the avashear modules alone need a few megabytes)",
                   (lua_Integer)sb.cap);
    lua_setallocf(L, sb_alloc, NULL);
    sb.child = child;
    sb.abort_fd = abort_fd;
    sb.max_seconds = o->max_seconds;
    sb.max_instructions = o->max_instructions;
    sb.hook_count = SB_HOOK_COUNT;
    if (o->max_instructions > 0 && o->max_instructions < SB_HOOK_COUNT)
        sb.hook_count = (int)o->max_instructions;
    /* folders */
    if (getcwd(cwd, sizeof cwd) == NULL)
        luaL_error(L, "sandbox: cannot tell the current folder: %s",
                   strerror(errno));
    sb.cwd = strdup(cwd);
    sb.roots[0] = sb_folder(L, o->dir != NULL ? o->dir : ".", 1);
    sb.nroots = 1;
    for (i = 0; i < o->nread && i < SANDBOX_MAX_READ; i++)
        sb.roots[sb.nroots++] = sb_folder(L, o->read[i], 0);
    if (sb.cwd == NULL)
        luaL_error(L, "sandbox: not enough memory");
    if (!sb.inprocess)
        sb_limit_data(sb.cap);
    /* libraries, then only the host's folders for Lua modules, no C ones */
    lua_pushboolean(L, 1); /* no LUA_PATH or LUA_CPATH */
    lua_setfield(L, LUA_REGISTRYINDEX, "LUA_NOENV");
    luaL_openlibs(L);
    luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_PRELOAD_TABLE);
    lua_pushcfunction(L, luaopen_avashear_core);
    lua_setfield(L, -2, "avashear.core");
    lua_pop(L, 1);
    lua_getglobal(L, "package");
    top = lua_gettop(L);
    lua_pushliteral(L, "");
    lua_setfield(L, top, "path");
    host_setpath(L, noenv);
    lua_pushliteral(L, "");
    lua_setfield(L, top, "cpath");
    lua_pushnil(L);
    lua_setfield(L, top, "loadlib");
    lua_getfield(L, top, "searchers"); /* preload and Lua files only */
    for (i = (int)luaL_len(L, -1); i > 2; i--) {
        lua_pushnil(L);
        lua_rawseti(L, -2, i);
    }
    lua_pop(L, 1);
    avashear_lua_set_interrupt(L, &host_interrupted);
    /* checked io and os, before any module captures them */
    sb_replace_io_os(L);
    lua_getglobal(L, "require");
    lua_pushliteral(L, "avashear");
    if (lua_pcall(L, 1, 0, 0) != LUA_OK)
        luaL_error(L, "sandbox: cannot load the avashear modules: %s",
                   lua_tostring(L, -1));
    lua_getglobal(L, "require");
    lua_pushliteral(L, "avashear.help");
    if (lua_pcall(L, 1, 0, 0) != LUA_OK)
        lua_pop(L, 1); /* help is a convenience */
    /* close the door: no new code from files, no debug, no bytecode */
    lua_pushliteral(L, "");
    lua_setfield(L, top, "path");
    lua_getfield(L, top, "searchers");
    lua_pushnil(L);
    lua_rawseti(L, -2, 2);
    lua_pop(L, 1);
    lua_getfield(L, top, "loaded");
    lua_pushnil(L);
    lua_setfield(L, -2, "debug");
    lua_pop(L, 2);
    lua_getglobal(L, "load");
    realload = lua_gettop(L);
    lua_getglobal(L, "collectgarbage");
    realgc = lua_gettop(L);
    for (i = 0; i < 4; i++) {
        static const char *const gone[] = {"debug", "dofile", "loadfile",
                                           "load"};
        lua_pushnil(L);
        lua_setglobal(L, gone[i]);
    }
    lua_getglobal(L, "string");
    lua_pushnil(L);
    lua_setfield(L, -2, "dump");
    {
        static const char *const nostring[] = {"dump", NULL};
        sb_refuse(L, "string.", nostring);
    }
    lua_pop(L, 1);
    /* a file handle that reaches the script (csv.write_text's writer) must
     * not open the way to the methods the modules call on io.stderr */
    luaL_getmetatable(L, LUA_FILEHANDLE);
    lua_pushboolean(L, 0);
    lua_setfield(L, -2, "__metatable");
    lua_pop(L, 1);
    sb_newenv(L, realload, realgc);
    lua_replace(L, realload);
    lua_settop(L, realload);
    lua_gc(L, LUA_GCRESTART); /* main() stops it while building the state */
    lua_gc(L, LUA_GCGEN, 0, 0);
}

/* ------------------------------------------------------------------------
** Running a chunk under the limits.
** ---------------------------------------------------------------------- */

/* (thread, error, traceback?) -> the message, under lua_pcall: an error
 * object's __tostring is the script's code. */
static int sb_describe(lua_State *L)
{
    lua_State *co = lua_tothread(L, 1);
    const char *msg = lua_tostring(L, 2);
    if (msg == NULL) {
        if (luaL_callmeta(L, 2, "__tostring") && lua_type(L, -1) == LUA_TSTRING)
            return 1;
        msg = lua_pushfstring(L, "(error object is a %s value)",
                              luaL_typename(L, 2));
    }
    if (lua_toboolean(L, 3))
        luaL_traceback(L, co, msg, 0);
    else
        lua_pushstring(L, msg);
    return 1;
}

/* Runs the function below its nargs arguments on the top of L in a new
 * coroutine.  Returns 0 with the results in their place (*nres of them),
 * or the exit code (1, or 130 after Ctrl-C) with the message there. */
static int sb_run(lua_State *L, int nargs, int traceback, int *nres)
{
    int base = lua_gettop(L) - nargs, status, n = 0;
    lua_State *co = lua_newthread(L);
    struct sigaction sa;
    lua_insert(L, base);         /* the thread below the function */
    lua_xmove(L, co, nargs + 1);
    sb.co = co;
    sb.tripped = SB_NONE;
    sb.after_trip = 0;
    sb.executed = 0;
    host_interrupted = 0;
    lua_sethook(co, sb_hook, LUA_MASKCOUNT, sb.hook_count);
    lua_sethook(L, sb_hook, LUA_MASKCOUNT, sb.hook_count); /* finalizers */
    if (sb.inprocess)
        sb.started = clock();
    else {
        memset(&sa, 0, sizeof sa);
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESTART;
        sa.sa_handler = sb_on_sigprof;
        sigaction(SIGPROF, &sa, NULL);
        sa.sa_handler = sb_on_sigint;
        sigaction(SIGINT, &sa, NULL);
        snprintf(sb.message, sizeof sb.message,
                 "sandbox: CPU limit of %g s exceeded", sb.max_seconds);
        sb_set_abort(sb.message, 1);
        if (sb.max_seconds > 0)
            sb_timer(sb.max_seconds, SB_GRACE_SECONDS);
    }
    status = lua_resume(co, L, nargs, &n);
    sb.refuse = 0;
    if (sb.tripped == SB_NONE && sb_cpu_expired)
        sb_trip(SB_CPU); /* the timer stopped the engine */
    if (sb.tripped != SB_NONE) { /* even if the script went on to the end */
        lua_settop(L, base - 1);
        lua_pushstring(L, sb.message);
        return sb.tripped == SB_INTERRUPT ? 130 : 1;
    }
    if (status == LUA_OK) {
        lua_xmove(co, L, n);
        lua_remove(L, base);
        *nres = n;
        return 0;
    }
    if (status == LUA_YIELD) {
        lua_settop(L, base - 1);
        lua_pushliteral(L, "attempt to yield from outside a coroutine");
        return 1;
    }
    if (sb.refused > 0 && (status == LUA_ERRMEM
                           || (lua_type(co, -1) == LUA_TSTRING
                               && strcmp(lua_tostring(co, -1),
                                         "not enough memory") == 0))) {
        lua_settop(L, base - 1);
        lua_pushliteral(L, "sandbox: memory limit of ");
        sb_size_text(L, sb.cap);
        lua_pushliteral(L, " reached (not enough memory)");
        lua_concat(L, 3);
        return 1;
    }
    lua_pushcfunction(L, sb_describe);
    lua_pushvalue(L, base);       /* the thread */
    lua_xmove(co, L, 1);          /* the error object */
    lua_pushboolean(L, traceback);
    if (lua_pcall(L, 3, 1, 0) != LUA_OK || sb.tripped != SB_NONE) {
        lua_pop(L, 1);
        lua_pushstring(L, sb.tripped != SB_NONE
                              ? sb.message : "(error object is not a string)");
    }
    lua_remove(L, base);
    return sb.tripped == SB_INTERRUPT ? 130 : 1;
}

/* ------------------------------------------------------------------------
** avashear --sandbox SCRIPT [ARGS]
** ---------------------------------------------------------------------- */

int sandbox_script(lua_State *L, const struct sandbox_options *o,
                   char **argv, int argc, int script, int noenv)
{
    const char *fname = argv[script];
    int env, i, n, nres, code;
    sb_setup(L, o, noenv, 0, STDERR_FILENO);
    env = lua_gettop(L);
    /* arg as in lua5.4: the script at 0, its arguments after it */
    lua_createtable(L, argc - script - 1 > 0 ? argc - script - 1 : 0,
                    script + 1);
    for (i = 0; i < argc; i++) {
        lua_pushstring(L, argv[i]);
        lua_rawseti(L, -2, i - script);
    }
    lua_setfield(L, env, "arg");
    if (strcmp(fname, "-") == 0 && strcmp(argv[script - 1], "--") != 0)
        fname = NULL; /* stdin */
    if (luaL_loadfilex(L, fname, "t") != LUA_OK) { /* source text only */
        const char *msg = lua_tostring(L, -1);
        if (msg != NULL && strstr(msg, "attempt to load a binary chunk"))
            msg = lua_pushfstring(L, "sandbox: cannot run '%s': binary "
                                     "chunks are not allowed (text only)",
                                  fname != NULL ? fname : "stdin");
        host_message(host_progname, msg);
        return 1;
    }
    lua_pushvalue(L, env);
    lua_setupvalue(L, -2, 1); /* _ENV */
    n = argc - script - 1;
    luaL_checkstack(L, n + 3, "too many arguments to script");
    for (i = script + 1; i < argc; i++)
        lua_pushstring(L, argv[i]);
    code = sb_run(L, n, 1, &nres);
    if (code != 0)
        host_message(host_progname, lua_tostring(L, -1));
    return code;
}

/* ------------------------------------------------------------------------
** In-process: sandbox_new, sandbox_do, sandbox_close (see the top).
** ---------------------------------------------------------------------- */

#define SB_ENV_KEY "avashear.sandbox.env" /* in the registry */

static int sb_new_main(lua_State *L)
{
    const struct sandbox_options *o =
        (const struct sandbox_options *)lua_touserdata(L, 1);
    sb_setup(L, o, 0, 0, -1);
    lua_setfield(L, LUA_REGISTRYINDEX, SB_ENV_KEY);
    return 0;
}

lua_State *sandbox_new(const struct sandbox_options *o, char *error,
                       size_t size)
{
    lua_State *L;
    if (sb.inprocess) {
        snprintf(error, size, "sandbox: an in-process sandbox is already "
                              "open (one at a time)");
        return NULL;
    }
    memset(&sb, 0, sizeof sb);
    sb.inprocess = 1;
    sb.abort_fd = -1;
    if ((L = luaL_newstate()) == NULL) {
        snprintf(error, size, "sandbox: not enough memory");
        sb.inprocess = 0;
        return NULL;
    }
    lua_gc(L, LUA_GCSTOP); /* as the host's main; sb_setup restarts it */
    lua_pushcfunction(L, sb_new_main);
    lua_pushlightuserdata(L, (void *)o);
    if (lua_pcall(L, 1, 0, 0) != LUA_OK) {
        const char *msg = lua_tostring(L, -1);
        snprintf(error, size, "%s", msg != NULL ? msg : "sandbox: the setup "
                                                  "failed");
        sandbox_close(L);
        return NULL;
    }
    return L;
}

struct sb_do_args {
    const char *code, *name;
    size_t len;
    int status;
};

static int sb_do_main(lua_State *L)
{
    struct sb_do_args *a = (struct sb_do_args *)lua_touserdata(L, 1);
    int nres, nargs = lua_gettop(L) - 1;
    a->status = 1;
    if (luaL_loadbufferx(L, a->code, a->len, a->name, "t") != LUA_OK)
        return 1; /* the message */
    lua_getfield(L, LUA_REGISTRYINDEX, SB_ENV_KEY);
    lua_setupvalue(L, -2, 1); /* _ENV */
    lua_insert(L, 2);         /* the chunk below its arguments */
    a->status = sb_run(L, nargs, 0, &nres);
    return a->status != 0 ? 1 : 0;
}

int sandbox_do(lua_State *L, const char *code, size_t len, const char *name,
               int nargs)
{
    struct sb_do_args a;
    int top = lua_gettop(L) - nargs;
    a.code = code;
    a.len = len;
    a.name = name;
    a.status = 1;
    lua_pushcfunction(L, sb_do_main);
    lua_insert(L, top + 1);
    lua_pushlightuserdata(L, &a);
    lua_insert(L, top + 2);
    if (lua_pcall(L, nargs + 1, 1, 0) != LUA_OK) { /* outside the chunk */
        if (lua_type(L, -1) != LUA_TSTRING) {
            lua_pop(L, 1);
            lua_pushliteral(L, "(error object is not a string)");
        }
        return 1;
    }
    if (a.status == 0)
        lua_settop(L, top);
    return a.status;
}

void sandbox_memory(size_t *used, size_t *peak, size_t *cap)
{
    *used = sb.used;
    *peak = sb.peak;
    *cap = sb.cap;
}

size_t sandbox_close(lua_State *L)
{
    size_t left;
    int i;
    if (L != NULL)
        lua_close(L); /* the finalizers run with the hook still set */
    left = sb.used;
    for (i = 0; i < sb.nroots; i++)
        free(sb.roots[i]);
    free(sb.cwd);
    memset(&sb, 0, sizeof sb);
    sb.abort_fd = -1;
    host_interrupted = 0; /* raised by a limit */
    return left;
}

/* ------------------------------------------------------------------------
** sandbox.run(code [, options]) in a forked child.
** ---------------------------------------------------------------------- */

struct sb_child_args {
    struct sandbox_options o;
    const char *code, *name, *arg0;
    size_t len;
    const char **args;
    int nargs, noenv, fd;
};

/* The results, serialized by the child: a growing buffer outside Lua. */
struct sb_out {
    char *p;
    size_t n, cap;
};

static void sb_put(lua_State *L, struct sb_out *b, const void *data,
                   size_t len)
{
    if (b->n + len > b->cap) {
        size_t cap = b->cap > 0 ? b->cap : 256;
        char *p;
        while (cap < b->n + len)
            cap *= 2;
        if ((p = realloc(b->p, cap)) == NULL)
            luaL_error(L, "not enough memory");
        b->p = p;
        b->cap = cap;
    }
    memcpy(b->p + b->n, data, len);
    b->n += len;
}

static void sb_put_tag(lua_State *L, struct sb_out *b, char tag)
{
    sb_put(L, b, &tag, 1);
}

static void sb_put_string(lua_State *L, struct sb_out *b, const char *s,
                          size_t len)
{
    uint64_t n = len;
    sb_put_tag(L, b, 's');
    sb_put(L, b, &n, sizeof n);
    sb_put(L, b, s, len);
}

/* nil, booleans, numbers, strings and tables of them go as they are; any
 * other value as its tostring. */
static void sb_put_value(lua_State *L, struct sb_out *b, int idx, int seen,
                         int depth)
{
    size_t len;
    const char *s;
    idx = lua_absindex(L, idx);
    luaL_checkstack(L, 8, "results nest too deeply");
    switch (lua_type(L, idx)) {
    case LUA_TNIL:
        sb_put_tag(L, b, 'n');
        break;
    case LUA_TBOOLEAN:
        sb_put_tag(L, b, lua_toboolean(L, idx) ? 't' : 'f');
        break;
    case LUA_TNUMBER:
        if (lua_isinteger(L, idx)) {
            int64_t i = (int64_t)lua_tointeger(L, idx);
            sb_put_tag(L, b, 'i');
            sb_put(L, b, &i, sizeof i);
        }
        else {
            double d = (double)lua_tonumber(L, idx);
            sb_put_tag(L, b, 'd');
            sb_put(L, b, &d, sizeof d);
        }
        break;
    case LUA_TSTRING:
        s = lua_tolstring(L, idx, &len);
        sb_put_string(L, b, s, len);
        break;
    case LUA_TTABLE: {
        uint64_t count = 0;
        if (depth >= SB_DEPTH)
            luaL_error(L, "sandbox.run: the results nest tables deeper than "
                          "%d", SB_DEPTH);
        lua_pushvalue(L, idx);
        if (lua_rawget(L, seen) != LUA_TNIL)
            luaL_error(L, "sandbox.run: a result holds a cycle (a table "
                          "inside itself)");
        lua_pop(L, 1);
        lua_pushvalue(L, idx);
        lua_pushboolean(L, 1);
        lua_rawset(L, seen);
        lua_pushnil(L);
        while (lua_next(L, idx) != 0) {
            count++;
            lua_pop(L, 1);
        }
        sb_put_tag(L, b, 'T');
        sb_put(L, b, &count, sizeof count);
        lua_pushnil(L);
        while (lua_next(L, idx) != 0) {
            int kt = lua_type(L, -2);
            if (kt == LUA_TNUMBER || kt == LUA_TSTRING || kt == LUA_TBOOLEAN)
                sb_put_value(L, b, -2, seen, depth + 1);
            else {
                s = luaL_tolstring(L, -2, &len);
                sb_put_string(L, b, s, len);
                lua_pop(L, 1);
            }
            sb_put_value(L, b, -1, seen, depth + 1);
            lua_pop(L, 1);
        }
        lua_pushvalue(L, idx);
        lua_pushnil(L);
        lua_rawset(L, seen);
        break;
    }
    default:
        s = luaL_tolstring(L, idx, &len);
        sb_put_string(L, b, s, len);
        lua_pop(L, 1);
        break;
    }
}

static void sb_write_record(int fd, char kind, const char *data, size_t len)
{
    char head[16];
    size_t n = sb_record_header(head, kind, (uint64_t)len);
    sb_write_all(fd, head, n);
    sb_write_all(fd, data, len);
}

static int sb_child_main(lua_State *L)
{
    struct sb_child_args *a = (struct sb_child_args *)lua_touserdata(L, 1);
    struct sb_out out = {NULL, 0, 0};
    int env, i, nres, code, seen;
    uint64_t count;
    sb_setup(L, &a->o, a->noenv, 1, a->fd);
    env = lua_gettop(L);
    lua_createtable(L, a->nargs, 1);
    lua_pushstring(L, a->arg0);
    lua_rawseti(L, -2, 0);
    for (i = 0; i < a->nargs; i++) {
        lua_pushstring(L, a->args[i]);
        lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, env, "arg");
    if (luaL_loadbufferx(L, a->code, a->len, a->name, "t") != LUA_OK)
        return lua_error(L);
    lua_pushvalue(L, env);
    lua_setupvalue(L, -2, 1);
    luaL_checkstack(L, a->nargs + 3, "too many arguments");
    for (i = 0; i < a->nargs; i++)
        lua_pushstring(L, a->args[i]);
    code = sb_run(L, a->nargs, 0, &nres);
    if (code != 0)
        return lua_error(L);
    lua_newtable(L);
    seen = lua_gettop(L);
    count = (uint64_t)nres;
    sb_put(L, &out, &count, sizeof count);
    for (i = 0; i < nres; i++)
        sb_put_value(L, &out, seen - nres + i, seen, 0);
    fflush(stdout);
    fflush(stderr);
    sb.abort_fd = -1; /* from here on, the record is the answer */
    sb_write_record(a->fd, 'R', out.p, out.n);
    free(out.p);
    return 0;
}

static void sb_child(struct sb_child_args *a)
{
    lua_State *L;
    signal(SIGINT, sb_on_sigint);
    L = luaL_newstate();
    if (L == NULL) {
        sb_write_record(a->fd, 'E', "not enough memory", 17);
        _exit(0);
    }
    lua_pushcfunction(L, sb_child_main);
    lua_pushlightuserdata(L, a);
    if (lua_pcall(L, 1, 0, 0) != LUA_OK) {
        const char *msg = lua_tostring(L, -1);
        if (msg == NULL)
            msg = "(error object is not a string)";
        fflush(stdout);
        fflush(stderr);
        sb.abort_fd = -1;
        sb_write_record(a->fd, 'E', msg, strlen(msg));
    }
    fflush(stdout);
    fflush(stderr);
    _exit(0);
}

/* The parent's side: reads the record back into Lua values. */
struct sb_in {
    const char *p, *end;
};

static int sb_get(struct sb_in *r, void *out, size_t n)
{
    if ((size_t)(r->end - r->p) < n)
        return 0;
    memcpy(out, r->p, n);
    r->p += n;
    return 1;
}

static int sb_get_value(lua_State *L, struct sb_in *r, int depth)
{
    char tag;
    uint64_t n, i;
    int64_t iv;
    double d;
    if (!sb_get(r, &tag, 1))
        return 0;
    luaL_checkstack(L, 4, "results nest too deeply");
    switch (tag) {
    case 'n': lua_pushnil(L); return 1;
    case 't': lua_pushboolean(L, 1); return 1;
    case 'f': lua_pushboolean(L, 0); return 1;
    case 'i':
        if (!sb_get(r, &iv, sizeof iv))
            return 0;
        lua_pushinteger(L, (lua_Integer)iv);
        return 1;
    case 'd':
        if (!sb_get(r, &d, sizeof d))
            return 0;
        lua_pushnumber(L, (lua_Number)d);
        return 1;
    case 's':
        if (!sb_get(r, &n, sizeof n) || n > (uint64_t)(r->end - r->p))
            return 0;
        lua_pushlstring(L, r->p, (size_t)n);
        r->p += n;
        return 1;
    case 'T':
        if (depth > SB_DEPTH || !sb_get(r, &n, sizeof n)
            || n > (uint64_t)(r->end - r->p) / 2)
            return 0;
        lua_createtable(L, 0, n < 1024 ? (int)n : 1024);
        for (i = 0; i < n; i++) {
            if (!sb_get_value(L, r, depth + 1))
                return 0;
            if (lua_isnil(L, -1)
                || (lua_type(L, -1) == LUA_TNUMBER
                    && lua_tonumber(L, -1) != lua_tonumber(L, -1))
                || !sb_get_value(L, r, depth + 1))
                return 0;
            lua_rawset(L, -3);
        }
        return 1;
    default:
        return 0;
    }
}

static const char *sb_string_option(lua_State *L, int t, const char *key)
{
    const char *s = NULL;
    int type = lua_getfield(L, t, key);
    if (type == LUA_TSTRING)
        s = lua_tostring(L, -1); /* anchored by the options table */
    else if (type != LUA_TNIL)
        luaL_error(L, "sandbox.run: %s must be a string, got %s", key,
                   luaL_typename(L, -1));
    lua_pop(L, 1);
    return s;
}

static double sb_number_option(lua_State *L, int t, const char *key,
                               double dflt, int integral)
{
    double x;
    int type = lua_getfield(L, t, key);
    if (type == LUA_TNIL) {
        lua_pop(L, 1);
        return dflt;
    }
    x = type == LUA_TNUMBER ? (double)lua_tonumber(L, -1) : -1;
    if (type != LUA_TNUMBER || !(x >= 0) || !isfinite(x)
        || (integral && x != floor(x)))
        luaL_error(L, "sandbox.run: %s = %s is not %s >= 0", key,
                   luaL_tolstring(L, -1, NULL),
                   integral ? "an integer" : "a number of seconds");
    lua_pop(L, 1);
    return x;
}

/* Reads the options table at 2 into a; anchors strings in the table at 3. */
static void sb_run_options(lua_State *L, struct sb_child_args *a)
{
    static const char *const keys[] = {"args", "dir", "max_instructions",
                                       "max_memory", "max_seconds", "name",
                                       "read", NULL};
    const char *s;
    int i;
    luaL_checktype(L, 2, LUA_TTABLE);
    lua_pushnil(L);
    while (lua_next(L, 2) != 0) {
        const char *k = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2)
                                                       : NULL;
        for (i = 0; k != NULL && keys[i] != NULL; i++)
            if (strcmp(k, keys[i]) == 0)
                break;
        if (k == NULL || keys[i] == NULL)
            luaL_error(L, "sandbox.run: unknown option '%s' (allowed: args, "
                          "dir, max_instructions, max_memory, max_seconds, "
                          "name, read)", luaL_tolstring(L, -2, NULL));
        lua_pop(L, 1);
    }
    a->o.dir = sb_string_option(L, 2, "dir");
    if (lua_getfield(L, 2, "read") == LUA_TSTRING)
        a->o.read[a->o.nread++] = lua_tostring(L, -1);
    else if (lua_istable(L, -1)) {
        int n = (int)luaL_len(L, -1);
        if (n > SANDBOX_MAX_READ)
            luaL_error(L, "sandbox.run: read lists %d folders, at most %d",
                       n, SANDBOX_MAX_READ);
        for (i = 1; i <= n; i++) {
            if (lua_geti(L, -1, i) != LUA_TSTRING)
                luaL_error(L, "sandbox.run: read[%d] must be a string", i);
            a->o.read[a->o.nread++] = lua_tostring(L, -1);
            lua_rawseti(L, 3, (lua_Integer)luaL_len(L, 3) + 1); /* anchor */
        }
    }
    else if (!lua_isnil(L, -1))
        luaL_error(L, "sandbox.run: read must be a folder or a list of "
                      "folders");
    lua_pop(L, 1);
    if (lua_getfield(L, 2, "max_memory") == LUA_TSTRING) {
        if (!sandbox_parse_size(lua_tostring(L, -1), &a->o.max_memory))
            luaL_error(L, "sandbox.run: max_memory = '%s' is not a size such "
                          "as 256M", lua_tostring(L, -1));
        lua_pop(L, 1);
    }
    else {
        lua_pop(L, 1);
        a->o.max_memory = (size_t)sb_number_option(L, 2, "max_memory",
                                                   (double)a->o.max_memory, 1);
    }
    a->o.max_seconds = sb_number_option(L, 2, "max_seconds",
                                        a->o.max_seconds, 0);
    if (a->o.max_seconds > 1e8)
        a->o.max_seconds = 1e8;
    a->o.max_instructions = (long long)sb_number_option(
        L, 2, "max_instructions", (double)a->o.max_instructions, 1);
    if ((s = sb_string_option(L, 2, "name")) != NULL) {
        if (s[0] == '=' || s[0] == '@') {
            a->name = s;
            a->arg0 = s + 1;
        }
        else {
            a->name = lua_pushfstring(L, "=%s", s);
            lua_rawseti(L, 3, (lua_Integer)luaL_len(L, 3) + 1); /* anchor */
            a->arg0 = s;
        }
    }
    if (lua_getfield(L, 2, "args") != LUA_TNIL) {
        int n;
        luaL_checktype(L, -1, LUA_TTABLE);
        n = (int)luaL_len(L, -1);
        a->args = (const char **)lua_newuserdatauv(L, (size_t)(n + 1)
                                                   * sizeof(char *), 0);
        lua_rawseti(L, 3, (lua_Integer)luaL_len(L, 3) + 1);
        for (i = 1; i <= n; i++) {
            int t = lua_geti(L, -1, i);
            if (t != LUA_TSTRING && t != LUA_TNUMBER)
                luaL_error(L, "sandbox.run: args[%d] must be a string, got "
                              "%s", i, luaL_typename(L, -1));
            a->args[i - 1] = luaL_tolstring(L, -1, NULL);
            lua_rawseti(L, 3, (lua_Integer)luaL_len(L, 3) + 1);
            lua_pop(L, 1);
        }
        a->nargs = n;
    }
    lua_pop(L, 1);
}

static int sb_lua_run(lua_State *L)
{
    struct sb_child_args a;
    luaL_Buffer b;
    const char *data;
    size_t n;
    int fds[2], status = 0, forwarded = 0;
    pid_t pid;
    memset(&a, 0, sizeof a);
    sandbox_options_init(&a.o);
    a.code = luaL_checklstring(L, 1, &a.len);
    a.name = "=(sandbox.run)";
    a.arg0 = "(sandbox.run)";
    lua_settop(L, 2);
    lua_newtable(L); /* 3: anchors the strings the child reads */
    if (!lua_isnil(L, 2))
        sb_run_options(L, &a);
    lua_getfield(L, LUA_REGISTRYINDEX, "LUA_NOENV");
    a.noenv = lua_toboolean(L, -1);
    lua_pop(L, 1);
    fflush(NULL); /* or the child would write our buffers again */
    if (pipe(fds) != 0) {
        lua_pushboolean(L, 0);
        lua_pushfstring(L, "sandbox.run: cannot start: %s", strerror(errno));
        return 2;
    }
    fcntl(fds[0], F_SETFD, FD_CLOEXEC);
    fcntl(fds[1], F_SETFD, FD_CLOEXEC);
    pid = fork();
    if (pid < 0) {
        int e = errno;
        close(fds[0]);
        close(fds[1]);
        lua_pushboolean(L, 0);
        lua_pushfstring(L, "sandbox.run: cannot start: %s", strerror(e));
        return 2;
    }
    if (pid == 0) {
        close(fds[0]);
        a.fd = fds[1];
        sb_child(&a); /* does not return */
    }
    close(fds[1]);
    luaL_buffinit(L, &b);
    for (;;) {
        char *p = luaL_prepbuffer(&b);
        ssize_t r = read(fds[0], p, LUAL_BUFFERSIZE);
        if (r > 0)
            luaL_addsize(&b, (size_t)r);
        else if (r < 0 && errno == EINTR) {
            if (host_interrupted && !forwarded) { /* Ctrl-C: the child too */
                kill(pid, SIGINT);
                forwarded = 1;
            }
        }
        else
            break;
    }
    luaL_pushresult(&b);
    close(fds[0]);
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
        ;
    data = lua_tolstring(L, -1, &n);
    if (n >= 9 && (data[0] == 'R' || data[0] == 'E')) {
        uint64_t len;
        memcpy(&len, data + 1, sizeof len);
        if (len <= n - 9) {
            struct sb_in r;
            uint64_t count, i;
            r.p = data + 9;
            r.end = r.p + len;
            if (data[0] == 'E') {
                lua_pushboolean(L, 0);
                lua_pushlstring(L, r.p, (size_t)len);
                return 2;
            }
            if (sb_get(&r, &count, sizeof count) && count < 100000) {
                int top = lua_gettop(L);
                luaL_checkstack(L, (int)count + 2, "too many results");
                lua_pushboolean(L, 1);
                for (i = 0; i < count; i++)
                    if (!sb_get_value(L, &r, 0))
                        break;
                if (i == count)
                    return (int)count + 1;
                lua_settop(L, top);
            }
        }
    }
    lua_pushboolean(L, 0);
    if (WIFSIGNALED(status))
        lua_pushfstring(L, "sandbox.run: the sandboxed chunk ended without a "
                           "result (killed by signal %d)", WTERMSIG(status));
    else
        lua_pushfstring(L, "sandbox.run: the sandboxed chunk ended without a "
                           "result (exit status %d)", WEXITSTATUS(status));
    return 2;
}

void sandbox_open(lua_State *L)
{
    lua_createtable(L, 0, 1);
    lua_pushcfunction(L, sb_lua_run);
    lua_setfield(L, -2, "run");
    lua_setglobal(L, "sandbox");
}
