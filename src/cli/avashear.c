/* avashear host program: runs scenario scripts and opens the REPL, after lua.c.
 *
 * avashear [options] [script [args]] behaves as lua5.4 does (arg, -e, -i,
 * -l, -v, -E, -W, "-", "--"), with the engine linked in: require
 * "avashear" needs no .so.  Differences, and why:
 * - without a script it opens the REPL even when stdin is a pipe (without
 *   prompts), so that the REPL can be tested and scripted line by line;
 *   "avashear -" runs stdin as one chunk;
 * - the REPL and -e code get the globals ava and help (scripts require
 *   the module, so they also run in a stock lua5.4);
 * - LUA_INIT is not run: a scenario's result must not depend on a user's
 *   Lua setup (and a sandbox, issue 6, must not run it at all);
 * - exit codes: 0 ok, 1 error, 2 bad usage, 130 stopped by Ctrl-C.
 * --sandbox SCRIPT runs an untrusted script (sandbox.c, docs/sandbox.md),
 * and every state of the normal host has the global sandbox.run.
 * The hidden option --complete LINE prints the REPL's Tab completions of
 * the end of LINE, after any -e code, so that tests need no terminal. */
#define _POSIX_C_SOURCE 200809L

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lua.h>
#include <lauxlib.h>
#include <lualib.h>

#include "avashear/avashear.h"
#include "avashear_lua.h"
#include "host.h"
#include "sandbox.h"

/* Exit codes (documented in --help). */
#define EXIT_SCRIPT_ERROR 1
#define EXIT_USAGE 2
#define EXIT_INTERRUPTED 130 /* 128 + SIGINT, what a shell reports */

volatile int host_interrupted = 0;
const char *host_progname = "avashear";

/* ------------------------------------------------------------------------
** Ctrl-C.  A signal handler cannot touch a Lua state, except to set a hook
** (lua_sethook is safe there); the hook raises the error at the next
** instruction.  C loops in the engine see host_interrupted instead.
** ---------------------------------------------------------------------- */

/* The state running Lua code, or NULL when the program waits for input. */
static lua_State *volatile running = NULL;

/* The message carries no position, so it reads the same wherever the
 * signal lands; the traceback says where that was. */
static void host_stop(lua_State *L, lua_Debug *ar) {
    (void)ar;
    lua_sethook(L, NULL, 0, 0);
    lua_pushliteral(L, "interrupted!");
    lua_error(L);
}

/* Only a count hook, unlike lua.c's call and return hooks too: it fires
 * in Lua code alone, so a C function that is already failing with the
 * binding's "interrupted" (and the message handler it calls) is not hit
 * again, and the traceback stays clean. */
static void host_on_sigint(int sig) {
    lua_State *L = running;
    host_interrupted = 1;
    if (L != NULL) {
        /* Code that checks neither hook nor flag: a second Ctrl-C kills. */
        signal(sig, SIG_DFL);
        lua_sethook(L, host_stop, LUA_MASKCOUNT, 1);
    }
}

void host_catch_sigint(int on) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on ? host_on_sigint : SIG_DFL;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: a read at the prompt must return */
    sigaction(SIGINT, &sa, NULL);
}

/* ------------------------------------------------------------------------
** Running code and reporting errors.
** ---------------------------------------------------------------------- */

void host_message(const char *pname, const char *msg) {
    if (pname != NULL)
        fprintf(stderr, "%s: ", pname);
    fprintf(stderr, "%s\n", msg);
    fflush(stderr);
}

int host_report(lua_State *L, int status) {
    if (status != LUA_OK) {
        const char *msg = lua_tostring(L, -1);
        if (msg == NULL)
            msg = "(error object is not a string)";
        host_message(host_progname, msg);
        lua_pop(L, 1);
    }
    return status;
}

/* Turns any error object into a message with a traceback. */
static int host_msghandler(lua_State *L) {
    const char *msg = lua_tostring(L, 1);
    if (msg == NULL) {
        if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING)
            return 1; /* an object that describes itself: no traceback */
        msg = lua_pushfstring(L, "(error object is a %s value)",
                              luaL_typename(L, 1));
    }
    luaL_traceback(L, L, msg, 1);
    return 1;
}

int host_docall(lua_State *L, int narg, int nres) {
    int status;
    int base = lua_gettop(L) - narg;
    lua_pushcfunction(L, host_msghandler);
    lua_insert(L, base);
    host_interrupted = 0;
    running = L;
    host_catch_sigint(1);
    status = lua_pcall(L, narg, nres, base);
    host_catch_sigint(0);
    running = NULL;
    /* A Ctrl-C that landed in C code leaves the hook armed for later code. */
    if (lua_gethook(L) == host_stop)
        lua_sethook(L, NULL, 0, 0);
    lua_remove(L, base);
    return status;
}

static int host_dochunk(lua_State *L, int status) {
    if (status == LUA_OK)
        status = host_docall(L, 0, 0);
    return host_report(L, status);
}

static int host_dostring(lua_State *L, const char *s, const char *name) {
    return host_dochunk(L, luaL_loadbuffer(L, s, strlen(s), name));
}

/* -l mod or -l g=mod: global g (or mod) = require(mod). */
static int host_dolibrary(lua_State *L, const char *spec) {
    int status;
    const char *eq = strchr(spec, '=');
    const char *mod = eq ? eq + 1 : spec;
    lua_getglobal(L, "require");
    lua_pushstring(L, mod);
    status = host_docall(L, 1, 1);
    if (status == LUA_OK && eq == NULL)
        lua_setglobal(L, mod);
    else if (status == LUA_OK) { /* the name before '=' needs its own string */
        lua_pushlstring(L, spec, (size_t)(eq - spec));
        lua_insert(L, -2);
        lua_setglobal(L, lua_tostring(L, -2));
        lua_pop(L, 1);
    }
    return host_report(L, status);
}

/* ------------------------------------------------------------------------
** Command line.
** ---------------------------------------------------------------------- */

struct config {
    int script;           /* index of the script in argv, 0 if none */
    int interactive;      /* -i */
    int version;          /* -v, --version */
    int exec;             /* -e or -l given */
    int noenv;            /* -E */
    const char *complete; /* --complete WORD (hidden, for tests) */
    int sandbox;          /* --sandbox */
    const char *limit;    /* a sandbox option given, for the message */
    struct sandbox_options sb;
};

static void host_usage(FILE *f) {
    fprintf(f,
        "usage: avashear [options] [script [args]]\n"
        "Runs a scenario script; without one, opens the REPL.\n"
        "Options:\n"
        "  -e stat    execute string 'stat'\n"
        "  -i         enter the REPL after running the script\n"
        "  -l mod     require library 'mod' into global 'mod'\n"
        "  -l g=mod   require library 'mod' into global 'g'\n"
        "  -v         show version information (also --version)\n"
        "  -E         ignore LUA_PATH, LUA_CPATH and AVASHEAR_LUA_PATH\n"
        "  -W         turn warnings on\n"
        "  -h         show this help (also --help)\n"
        "  --sandbox  run an untrusted script: no io, os, package, debug,\n"
        "             files only below one folder, memory and CPU limits\n"
        "  --sandbox-dir DIR   the folder it may write (default: the\n"
        "                      current one, never / or your home)\n"
        "  --sandbox-read DIR  a folder it may also read (repeatable)\n"
        "  --max-memory SIZE   Lua heap cap, 256M by default (k, M, G; 0: none)\n"
        "  --max-seconds S     CPU time limit, 60 by default (0: none)\n"
        "  --max-instructions N  Lua instruction limit (default: none)\n"
        "  --         stop handling options\n"
        "  -          run stdin as a script and stop handling options\n"
        "In the REPL and in -e code, 'ava' is the avashear module and\n"
        "help(ava.solve) or help \"solve\" shows a function's options with\n"
        "units and defaults; help() lists the functions.  Scripts say\n"
        "local ava = require \"avashear\", so they also run in lua5.4.\n"
        "Environment:\n"
        "  AVASHEAR_LUA_PATH  ';'-separated folders searched first for the\n"
        "                     pure-Lua modules, instead of the built-in ones\n"
        "  LUA_PATH, LUA_CPATH  as in lua5.4\n"
        "In a normal run the global sandbox.run(code [, options]) runs a\n"
        "chunk in a sandboxed child, returning true, results... or false,\n"
        "message as pcall does (see docs/sandbox.md).\n"
        "Ctrl-C stops a running computation: the REPL returns to its prompt,\n"
        "a script stops with an 'interrupted' error; a second Ctrl-C\n"
        "ends the program if the computation does not stop.\n"
        "Exit status: 0 success, 1 error in a script or -e code, 2 bad\n"
        "usage, 130 interrupted by Ctrl-C; in --sandbox, a refusal or a\n"
        "limit is an error (1).\n");
}

static int host_badusage(const char *fmt, const char *what) {
    fprintf(stderr, "%s: ", host_progname);
    fprintf(stderr, fmt, what);
    fprintf(stderr, "\nTry 'avashear --help' for more information.\n");
    return 0;
}

/* The sandbox options that take a value; returns 0 on bad usage. */
static int host_sandboxarg(char **argv, int *i, struct config *cfg) {
    const char *a = argv[*i], *v = argv[*i + 1];
    struct sandbox_options *o = &cfg->sb;
    if (v == NULL)
        return host_badusage("'%s' needs an argument", a);
    (*i)++;
    cfg->limit = a;
    if (strcmp(a, "--sandbox-dir") == 0)
        o->dir = v;
    else if (strcmp(a, "--sandbox-read") == 0) {
        if (o->nread == SANDBOX_MAX_READ)
            return host_badusage("too many '%s' folders", a);
        o->read[o->nread++] = v;
    }
    else if (strcmp(a, "--max-memory") == 0) {
        if (!sandbox_parse_size(v, &o->max_memory))
            return host_badusage("'--max-memory' needs a size such as 256M, "
                                 "got '%s'", v);
    }
    else if (strcmp(a, "--max-seconds") == 0) {
        if (!sandbox_parse_seconds(v, &o->max_seconds))
            return host_badusage("'--max-seconds' needs a number of seconds "
                                 ">= 0, got '%s'", v);
    }
    else if (!sandbox_parse_count(v, &o->max_instructions))
        return host_badusage("'--max-instructions' needs a whole number >= "
                             "0, got '%s'", v);
    return 1;
}

/* Options that are followed by a value (skipped by host_runargs). */
static int host_takesvalue(const char *a) {
    return strcmp(a, "--complete") == 0 || strcmp(a, "--sandbox-dir") == 0
           || strcmp(a, "--sandbox-read") == 0
           || strcmp(a, "--max-memory") == 0
           || strcmp(a, "--max-seconds") == 0
           || strcmp(a, "--max-instructions") == 0;
}

/* What --sandbox cannot be combined with; returns 0 on bad usage. */
static int host_checksandbox(const struct config *cfg) {
    if (!cfg->sandbox) {
        if (cfg->limit != NULL)
            return host_badusage("'%s' needs --sandbox", cfg->limit);
        return 1;
    }
    if (cfg->exec || cfg->interactive || cfg->complete != NULL)
        return host_badusage("%s", "--sandbox runs a script: -e, -l, -i and "
                             "the REPL are not available in it");
    if (cfg->script == 0)
        return host_badusage("%s", "--sandbox needs a script (or - for "
                             "stdin)");
    return 1;
}

/* Reads the options before the script; returns 0 on bad usage. */
static int host_collectargs(char **argv, struct config *cfg) {
    int i;
    for (i = 1; argv[i] != NULL; i++) {
        const char *a = argv[i];
        if (a[0] != '-') { /* not an option: the script */
            cfg->script = i;
            return host_checksandbox(cfg);
        }
        if (strcmp(a, "-") == 0) {
            cfg->script = i;
            return host_checksandbox(cfg);
        }
        if (strcmp(a, "--") == 0) {
            if (argv[i + 1] != NULL)
                cfg->script = i + 1;
            return host_checksandbox(cfg);
        }
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            host_usage(stdout);
            exit(EXIT_SUCCESS);
        }
        if (strcmp(a, "-v") == 0 || strcmp(a, "--version") == 0)
            cfg->version = 1;
        else if (strcmp(a, "-i") == 0)
            cfg->interactive = 1;
        else if (strcmp(a, "-E") == 0)
            cfg->noenv = 1;
        else if (strcmp(a, "-W") == 0)
            ; /* done in host_runargs, in order */
        else if (strcmp(a, "--complete") == 0) {
            if (argv[i + 1] == NULL)
                return host_badusage("'%s' needs an argument", a);
            cfg->complete = argv[++i];
        }
        else if (strcmp(a, "--sandbox") == 0)
            cfg->sandbox = 1;
        else if (host_takesvalue(a)) {
            if (!host_sandboxarg(argv, &i, cfg))
                return 0;
        }
        else if ((a[1] == 'e' || a[1] == 'l') && a[2] == '\0') {
            /* like lua.c, a value starting with '-' is a missing value */
            if (argv[i + 1] == NULL || argv[i + 1][0] == '-')
                return host_badusage("'%s' needs an argument", a);
            cfg->exec = 1;
            i++;
        }
        else if (a[1] == 'e' || a[1] == 'l')
            cfg->exec = 1; /* -eSTAT, -lMOD */
        else
            return host_badusage("unrecognized option '%s'", a);
    }
    return host_checksandbox(cfg);
}

/* Runs -e, -l and -W in their order; returns 0 on the first error. */
static int host_runargs(lua_State *L, char **argv, int n) {
    int i;
    for (i = 1; i < n; i++) {
        const char *a = argv[i];
        const char *value;
        int status;
        if (strcmp(a, "-W") == 0) {
            lua_warning(L, "@on", 0);
            continue;
        }
        if (host_takesvalue(a)) {
            i++;
            continue;
        }
        if (a[0] != '-' || a[1] == '-')
            continue;
        if (a[1] != 'e' && a[1] != 'l')
            continue;
        value = a[2] != '\0' ? a + 2 : argv[++i];
        if (a[1] == 'e') {
            host_interactive_globals(L);
            status = host_dostring(L, value, "=(command line)");
        }
        else
            status = host_dolibrary(L, value);
        if (status != LUA_OK)
            return 0;
    }
    return 1;
}

/* arg as in lua5.4: arg[0] the script, arg[1..] its arguments, the
 * interpreter and its options at negative indices. */
static void host_createargtable(lua_State *L, char **argv, int argc, int script) {
    int i;
    lua_createtable(L, argc - script - 1 > 0 ? argc - script - 1 : 0, script + 1);
    for (i = 0; i < argc; i++) {
        lua_pushstring(L, argv[i]);
        lua_rawseti(L, -2, i - script);
    }
    lua_setglobal(L, "arg");
}

/* Pushes arg[1..n] for the script's main chunk (its ...). */
static int host_pushargs(lua_State *L) {
    int i, n;
    if (lua_getglobal(L, "arg") != LUA_TTABLE)
        luaL_error(L, "'arg' is not a table");
    n = (int)luaL_len(L, -1);
    luaL_checkstack(L, n + 3, "too many arguments to script");
    for (i = 1; i <= n; i++)
        lua_rawgeti(L, -i, i);
    lua_remove(L, -i);
    return n;
}

static int host_script(lua_State *L, char **argv, int script) {
    int status;
    const char *fname = argv[script];
    /* "-" is stdin, unless it came after "--" */
    if (strcmp(fname, "-") == 0 && strcmp(argv[script - 1], "--") != 0)
        fname = NULL;
    status = luaL_loadfile(L, fname);
    if (status == LUA_OK) {
        int n = host_pushargs(L);
        status = host_docall(L, n, LUA_MULTRET);
    }
    return host_report(L, status);
}

static void host_print_version(void) {
    printf("avashear %s with %s\n", ava_version(), LUA_COPYRIGHT);
    fflush(stdout);
}

/* ------------------------------------------------------------------------
** The state.
** ---------------------------------------------------------------------- */

/* Prepends "F/?.lua;F/?/init.lua" for each folder F of a ';'-list. */
static void host_addfolders(luaL_Buffer *b, const char *folders) {
    while (*folders != '\0') {
        size_t len = strcspn(folders, ";");
        if (len > 0) {
            luaL_addlstring(b, folders, len);
            luaL_addstring(b, "/?.lua;");
            luaL_addlstring(b, folders, len);
            luaL_addstring(b, "/?/init.lua;");
        }
        folders += len;
        if (*folders == ';')
            folders++;
    }
}

/* Where require finds the files of lua/avashear: the folders of
 * AVASHEAR_LUA_PATH if set, else the source tree of the build (so a
 * build runs without installing) and then the installed folder. */
void host_setpath(lua_State *L, int noenv) {
    luaL_Buffer b;
    const char *env = noenv ? NULL : getenv("AVASHEAR_LUA_PATH");
    lua_getglobal(L, "package");
    luaL_buffinit(L, &b);
    if (env != NULL && env[0] != '\0')
        host_addfolders(&b, env);
    else {
#ifdef AVA_LUA_DIR
        host_addfolders(&b, AVA_LUA_DIR);
#endif
#ifdef AVA_LUA_INSTALL_DIR
        host_addfolders(&b, AVA_LUA_INSTALL_DIR);
#endif
    }
    lua_getfield(L, -2, "path");
    luaL_addvalue(&b);
    luaL_pushresult(&b);
    lua_setfield(L, -2, "path");
    lua_pop(L, 1);
}

/* Everything a new state gets before user code runs (in a normal run;
 * sandbox.c sets up the state of --sandbox instead). */
static void host_openstate(lua_State *L, const struct config *cfg) {
    if (cfg->noenv) { /* package reads this flag to skip LUA_PATH & co */
        lua_pushboolean(L, 1);
        lua_setfield(L, LUA_REGISTRYINDEX, "LUA_NOENV");
    }
    luaL_openlibs(L);
    /* require "avashear" finds the engine linked into this program, not a .so */
    luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_PRELOAD_TABLE);
    lua_pushcfunction(L, luaopen_avashear_core);
    lua_setfield(L, -2, "avashear.core");
    lua_pop(L, 1);
    host_setpath(L, cfg->noenv);
    avashear_lua_set_interrupt(L, &host_interrupted);
    sandbox_open(L);
}

/* ------------------------------------------------------------------------
** Main.
** ---------------------------------------------------------------------- */

/* Runs in protected mode so that errors in the setup are reported too;
 * returns the exit code. */
static int host_main(lua_State *L) {
    int argc = (int)lua_tointeger(L, 1);
    char **argv = (char **)lua_touserdata(L, 2);
    const struct config *cfg = (const struct config *)lua_touserdata(L, 3);
    int nopts = cfg->script > 0 ? cfg->script : argc;
    luaL_checkversion(L);
    if (cfg->version)
        host_print_version();
    if (cfg->sandbox) {
        if (!host_runargs(L, argv, nopts)) /* -W only */
            lua_pushinteger(L, EXIT_SCRIPT_ERROR);
        else
            lua_pushinteger(L, sandbox_script(L, &cfg->sb, argv, argc,
                                              cfg->script, cfg->noenv));
        return 1;
    }
    host_openstate(L, cfg);
    host_createargtable(L, argv, argc, cfg->script);
    lua_gc(L, LUA_GCRESTART);
    lua_gc(L, LUA_GCGEN, 0, 0);
    if (!host_runargs(L, argv, nopts)
        || (cfg->complete == NULL && cfg->script > 0
            && host_script(L, argv, cfg->script) != LUA_OK)) {
        lua_pushinteger(L, host_interrupted ? EXIT_INTERRUPTED : EXIT_SCRIPT_ERROR);
        return 1;
    }
    if (cfg->complete != NULL) { /* after -e, which may define objects */
        host_print_completions(L, cfg->complete);
        lua_pushinteger(L, EXIT_SUCCESS);
        return 1;
    }
    if (cfg->interactive || (cfg->script == 0 && !cfg->exec && !cfg->version)) {
        if (isatty(STDIN_FILENO) && !cfg->version) {
            host_print_version();
            printf("ava is the module; help() lists its functions, "
                   "Ctrl-D quits.\n");
        }
        host_repl(L);
    }
    lua_pushinteger(L, EXIT_SUCCESS);
    return 1;
}

int main(int argc, char **argv) {
    struct config cfg;
    lua_State *L;
    int status, code;
    if (argv[0] == NULL) { /* keep argv[0] valid for arg[-n] */
        static char *none[] = {"avashear", NULL};
        argc = 1;
        argv = none;
    }
    memset(&cfg, 0, sizeof cfg);
    sandbox_options_init(&cfg.sb);
    if (!host_collectargs(argv, &cfg))
        return EXIT_USAGE;
    L = luaL_newstate();
    if (L == NULL) {
        host_message(host_progname, "cannot create state: not enough memory");
        return EXIT_FAILURE;
    }
    lua_gc(L, LUA_GCSTOP); /* no collections while building the state */
    lua_pushcfunction(L, host_main);
    lua_pushinteger(L, argc);
    lua_pushlightuserdata(L, argv);
    lua_pushlightuserdata(L, &cfg);
    status = lua_pcall(L, 3, 1, 0);
    code = status == LUA_OK ? (int)lua_tointeger(L, -1) : EXIT_SCRIPT_ERROR;
    host_report(L, status);
    lua_close(L);
    return code;
}
