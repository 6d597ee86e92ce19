/* avashear host program: sandbox mode for untrusted scenarios (issue 6).
 *
 * One piece of C enforces both entry points:
 * - `avashear --sandbox SCRIPT [ARGS]`: this process becomes the sandbox;
 * - `sandbox.run(code [, options])`, a global of the normal host: a forked
 *   child becomes the sandbox and hands back ok, results... or false, message
 *   as pcall does.
 * Inside, the script sees an allow-list of globals (no io, package, debug,
 * dofile, loadfile; os keeps clock, time, date, difftime and a mkdir-only
 * execute; load of text only; require of the preloaded avashear modules
 * only), every file the avashear modules open is checked against one
 * writable folder (and optional read-only ones) with no '..', no symbolic
 * links and no path outside, and a capped allocator, a count hook and a CPU
 * timer hold memory and time.  docs/sandbox.md describes it for users.
 * The fuzzer runs the same sandbox in its own process (sandbox_new). */
#ifndef AVASHEAR_SANDBOX_H
#define AVASHEAR_SANDBOX_H

#include <stddef.h>

#include <lua.h>

#define SANDBOX_MAX_READ 16 /* --sandbox-read folders */

struct sandbox_options {
    const char *dir;                     /* writable folder, NULL: "." */
    const char *read[SANDBOX_MAX_READ];  /* read-only folders */
    int nread;
    size_t max_memory;                   /* bytes of Lua heap, 0: no cap */
    double max_seconds;                  /* CPU seconds, 0: no limit */
    long long max_instructions;          /* Lua VM instructions, 0: none */
};

/* Defaults of --sandbox: the current folder, 256M, 60 s, no count. */
void sandbox_options_init(struct sandbox_options *o);

/* "256M", "1G", "512k", "1048576" (k, M, G are powers of 1024); returns
 * 1 on success.  Seconds: a number >= 0.  Counts: an integer >= 0 (1e9
 * allowed). */
int sandbox_parse_size(const char *text, size_t *bytes);
int sandbox_parse_seconds(const char *text, double *seconds);
int sandbox_parse_count(const char *text, long long *count);

/* --sandbox: sets up L (a fresh state, before any library is opened) as
 * the sandbox, runs argv[script] ("-" is stdin) with the arguments after
 * it and reports any failure on stderr.  Returns the exit code: 0, 1 (an
 * error, or a limit), 130 (Ctrl-C).  A failing setup raises a Lua error. */
int sandbox_script(lua_State *L, const struct sandbox_options *o,
                   char **argv, int argc, int script, int noenv);

/* Defines the global table `sandbox` (sandbox.run) in a normal state. */
void sandbox_open(lua_State *L);

/* In-process sandbox (tests/fuzz/fuzz_lua_sandbox.c): a fresh state set up
 * by the code of --sandbox (the same globals, file checks, capped
 * allocator and count hook), but the process keeps its own limits and
 * signals: no RLIMIT_DATA, no CPU timer, no signal handlers, no fork, no
 * _exit.  max_seconds is measured by the count hook, so it stops Lua code
 * only; C code that never returns to Lua stops when the caller raises
 * host_interrupted.  Inside a C call (a sort comparator, a callback) the
 * limit is raised as a memory error, so that no xpcall message handler
 * runs with the hooks off; pcall inside the chunk then sees "not enough
 * memory", the result is still the limit's message.  Where --sandbox would
 * end the process (a limit caught again and again inside a C call), the
 * hook raises it at every instruction instead.  One in-process sandbox at
 * a time.
 *
 * sandbox_new returns the state, or NULL with the reason in error.  The
 * current folder (and o->dir, o->read) is taken as --sandbox takes it. */
lua_State *sandbox_new(const struct sandbox_options *o, char *error,
                       size_t size);

/* Runs code (text only, named name as in lua_load) in the sandbox's
 * environment under the limits, as sandbox.run runs it in its child, with
 * the nargs values on the top of L (popped) as its arguments.  Returns 0
 * (the results dropped), 1 (an error or a limit) or 130 (an interrupt)
 * with the message, a string, pushed on L. */
int sandbox_do(lua_State *L, const char *code, size_t len, const char *name,
               int nargs);

/* Bytes of Lua heap: now, the most so far, and the cap (0: none). */
void sandbox_memory(size_t *used, size_t *peak, size_t *cap);

/* Closes L (NULL: only forgets the sandbox) and returns the bytes that the
 * allocator still counts: 0 unless its accounting is wrong. */
size_t sandbox_close(lua_State *L);

#endif
