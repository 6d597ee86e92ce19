/* avashear host program: what its script runner (avashear.c) and REPL (repl.c) share. */
#ifndef AVASHEAR_HOST_H
#define AVASHEAR_HOST_H

#include <lua.h>

/* Non-zero after a Ctrl-C.  The binding polls it in long C loops (through
 * avashear_lua_set_interrupt), so it is an int, which POSIX systems store
 * atomically; it is cleared before each chunk runs and each line is read. */
extern volatile int host_interrupted;

/* Prefix of error messages: "avashear", or NULL inside the REPL. */
extern const char *host_progname;

/* SIGINT: on = 1 installs the handler, on = 0 restores the default. */
void host_catch_sigint(int on);

/* Calls the function below narg arguments with a traceback handler and with
 * Ctrl-C armed; returns the lua_pcall status. */
int host_docall(lua_State *L, int narg, int nres);

/* Prints the error on top of the stack (if status != LUA_OK) and pops it. */
int host_report(lua_State *L, int status);

/* Prints "pname: msg" on stderr (pname may be NULL). */
void host_message(const char *pname, const char *msg);

/* Prepends the folders of the pure-Lua modules to package.path (those of
 * AVASHEAR_LUA_PATH unless noenv, else the built-in ones). */
void host_setpath(lua_State *L, int noenv);

/* Defines the globals ava and help and registers the completer; once. */
void host_interactive_globals(lua_State *L);

/* Runs the read-eval-print loop until end of input. */
void host_repl(lua_State *L);

/* Prints the completions of word, one a line (the hidden --complete). */
void host_print_completions(lua_State *L, const char *word);

#endif
