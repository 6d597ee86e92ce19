/* avashear host program: the REPL, with readline editing, history and Tab completion. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <unistd.h>

#include <lua.h>
#include <lauxlib.h>

#ifdef AVA_USE_READLINE
#include <readline/readline.h>
#include <readline/history.h>
#endif

#include "host.h"

#define PROMPT "> "
#define PROMPT2 ">> "
#define EOFMARK "<eof>"
#define MARKLEN (sizeof(EOFMARK) - 1)

/* What reading one line gave. */
enum { LINE_EOF, LINE_OK, LINE_CANCEL };

/* What reading one chunk gave, besides a load status (LUA_OK, errors > 0). */
#define REPL_EOF (-1)
#define REPL_CANCEL (-2)

/* Registry keys. */
#define KEY_GLOBALS "avashear.host.globals"
#define KEY_COMPLETE "avashear.host.complete"
#define KEY_CANDIDATES "avashear.host.candidates"

/* stdin is a terminal: prompts, readline, history.  Otherwise the REPL
 * reads plain lines and prints no prompts, so it can be driven by a pipe. */
static int interactive = 0;

/* ------------------------------------------------------------------------
** The globals of interactive use.
** ---------------------------------------------------------------------- */

/* Pushes require(name), or reports why not and returns 0. */
static int host_require(lua_State *L, const char *name) {
    lua_getglobal(L, "require");
    lua_pushstring(L, name);
    return host_report(L, host_docall(L, 1, 1)) == LUA_OK;
}

void host_interactive_globals(lua_State *L) {
    if (lua_getfield(L, LUA_REGISTRYINDEX, KEY_GLOBALS) != LUA_TNIL) {
        lua_pop(L, 1);
        return;
    }
    lua_pop(L, 1);
    lua_pushboolean(L, 1);
    lua_setfield(L, LUA_REGISTRYINDEX, KEY_GLOBALS);
    /* A broken module leaves a working Lua REPL, after the message. */
    if (host_require(L, "avashear"))
        lua_setglobal(L, "ava");
    if (host_require(L, "avashear.help")) {
        lua_getfield(L, -1, "help");
        lua_setglobal(L, "help");
        lua_getfield(L, -1, "complete");
        lua_setfield(L, LUA_REGISTRYINDEX, KEY_COMPLETE);
        lua_pop(L, 1);
    }
}

/* ------------------------------------------------------------------------
** Completion: the candidates come from avashear.help.complete, in Lua.
** ---------------------------------------------------------------------- */

/* What ends a word for completion.  '.' and ':' are not here, so
 * "ava.rke.ex" or "p:su" is one word. */
static char word_breaks[] = " \t\n\"'`@$><=;|&{(,)[]+-*/%^#~";

/* Pushes the array of completions of the word that ends line[0..len),
 * which starts at line + start; returns 0 (pushing nothing) without a
 * completer or on its error, which is shown only when asked: inside
 * readline a message would garble the line being edited. */
static int host_candidates(lua_State *L, const char *line, size_t start,
                           size_t len, int verbose) {
    if (lua_getfield(L, LUA_REGISTRYINDEX, KEY_COMPLETE) != LUA_TFUNCTION) {
        lua_pop(L, 1);
        return 0;
    }
    lua_pushlstring(L, line + start, len - start); /* the word */
    lua_pushlstring(L, line, start);               /* what comes before */
    if (lua_pcall(L, 2, 1, 0) != LUA_OK || !lua_istable(L, -1)) {
        if (verbose)
            host_message(host_progname, luaL_tolstring(L, -1, NULL));
        lua_settop(L, lua_gettop(L) - (verbose ? 2 : 1));
        return 0;
    }
    return 1;
}

void host_print_completions(lua_State *L, const char *line) {
    size_t len = strlen(line), start = len;
    while (start > 0 && strchr(word_breaks, line[start - 1]) == NULL)
        start--;
    host_interactive_globals(L);
    if (host_candidates(L, line, start, len, 1)) {
        lua_Integer i, n = luaL_len(L, -1);
        for (i = 1; i <= n; i++) {
            if (lua_rawgeti(L, -1, i) == LUA_TSTRING)
                puts(lua_tostring(L, -1));
            lua_pop(L, 1);
        }
        lua_pop(L, 1);
    }
    fflush(stdout);
}

#ifdef AVA_USE_READLINE

/* readline's callbacks carry no user data. */
static lua_State *complete_L = NULL;
static int complete_start, complete_end; /* the word in rl_line_buffer */

/* The generator of rl_completion_matches: state 0 asks Lua once, later
 * calls hand out one candidate each (malloc'd, readline frees it). */
static char *host_complete_next(const char *text, int state) {
    static lua_Integer next = 1;
    lua_State *L = complete_L;
    char *match = NULL;
    (void)text; /* the word, which host_complete saw in rl_line_buffer */
    if (state == 0) {
        next = 1;
        if (!host_candidates(L, rl_line_buffer, (size_t)complete_start,
                             (size_t)complete_end, 0))
            lua_pushnil(L);
        lua_setfield(L, LUA_REGISTRYINDEX, KEY_CANDIDATES);
    }
    if (lua_getfield(L, LUA_REGISTRYINDEX, KEY_CANDIDATES) == LUA_TTABLE) {
        if (lua_rawgeti(L, -1, next++) == LUA_TSTRING)
            match = strdup(lua_tostring(L, -1));
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
    if (match == NULL) { /* done: let the array be collected */
        lua_pushnil(L);
        lua_setfield(L, LUA_REGISTRYINDEX, KEY_CANDIDATES);
    }
    return match;
}

static char **host_complete(const char *text, int start, int end) {
    complete_start = start;
    complete_end = end;
    rl_attempted_completion_over = 1;      /* Lua names, never file names */
    rl_completion_append_character = '\0'; /* "ava.rke" may go on with "." */
    return rl_completion_matches(text, host_complete_next);
}

/* ~/.avashear_history, or empty without HOME. */
static char history_path[4096] = "";

static void host_readline_init(lua_State *L) {
    const char *home = getenv("HOME");
    complete_L = L;
    rl_readline_name = "avashear"; /* for "$if avashear" in ~/.inputrc */
    rl_catch_signals = 0;          /* our SIGINT handler drops the line */
    rl_attempted_completion_function = host_complete;
    rl_completer_word_break_characters = word_breaks;
    rl_completer_quote_characters = "\"'"; /* help "so<Tab> closes the quote */
    using_history();
    if (home != NULL && home[0] != '\0'
        && snprintf(history_path, sizeof history_path, "%s/.avashear_history",
                    home) < (int)sizeof history_path) {
        history_truncate_file(history_path, 1000);
        if (read_history(history_path) != 0)
            write_history(history_path); /* append_history needs the file */
    }
    else
        history_path[0] = '\0';
}

static void host_saveline(const char *line) {
    if (!interactive || line[0] == '\0')
        return;
    add_history(line);
    if (history_path[0] != '\0') /* now, so a killed session keeps it */
        append_history(1, history_path);
}

/* The callback interface of readline, so that a Ctrl-C can drop the line
 * being edited, as in a shell: SIGINT is blocked except inside pselect,
 * which then fails with EINTR, so a signal that comes while readline
 * handles a key is not lost but noticed at once. */
static char *rl_result = NULL;
static int rl_finished = 0;

static void host_online(char *line) {
    rl_callback_handler_remove();
    rl_result = line;
    rl_finished = 1;
}

static int host_readline(lua_State *L, const char *prompt) {
    int fd = fileno(rl_instream != NULL ? rl_instream : stdin);
    int got = LINE_OK;
    sigset_t sigint, unblocked;
    sigemptyset(&sigint);
    sigaddset(&sigint, SIGINT);
    sigprocmask(SIG_BLOCK, &sigint, &unblocked);
    rl_finished = 0;
    rl_result = NULL;
    rl_callback_handler_install(prompt, host_online);
    while (!rl_finished) {
        fd_set fds;
        int ready;
        FD_ZERO(&fds);
        FD_SET(fd, &fds);
        ready = pselect(fd + 1, &fds, NULL, NULL, NULL, &unblocked);
        if (ready > 0)
            rl_callback_read_char();
        else if (ready < 0 && (errno != EINTR || host_interrupted)) {
            got = errno == EINTR ? LINE_CANCEL : LINE_EOF;
            rl_free_line_state();
            rl_callback_sigcleanup();
            rl_cleanup_after_signal();
            rl_callback_handler_remove();
            break;
        }
    }
    sigprocmask(SIG_SETMASK, &unblocked, NULL);
    if (got == LINE_CANCEL)
        fputc('\n', stdout);
    else if (rl_result == NULL)
        got = LINE_EOF;
    else {
        lua_pushstring(L, rl_result);
        free(rl_result);
    }
    return got;
}

#else

static void host_saveline(const char *line) {
    (void)line;
}

#endif

/* ------------------------------------------------------------------------
** Reading chunks, as lua.c does.
** ---------------------------------------------------------------------- */

/* Plain lines: a pipe, or a terminal in a build without readline. */
static char *getline_buf = NULL;
static size_t getline_size = 0;

static int host_getline(lua_State *L, const char *prompt) {
    char *buf;
    ssize_t n;
    if (prompt != NULL) {
        fputs(prompt, stdout);
        fflush(stdout);
    }
    n = getline(&getline_buf, &getline_size, stdin);
    buf = getline_buf;
    if (n < 0) {
        int cancel = ferror(stdin) && errno == EINTR && host_interrupted;
        clearerr(stdin);
        if (cancel && prompt != NULL)
            fputc('\n', stdout);
        return cancel ? LINE_CANCEL : LINE_EOF;
    }
    if (n > 0 && buf[n - 1] == '\n')
        n--;
    lua_pushlstring(L, buf, (size_t)n);
    return LINE_OK;
}

/* Pushes the next line of input; the prompt is _PROMPT or _PROMPT2. */
static int host_pushline(lua_State *L, int firstline) {
    const char *prompt = NULL;
    int got;
    if (interactive) {
        const char *name = firstline ? "_PROMPT" : "_PROMPT2";
        if (lua_getglobal(L, name) == LUA_TNIL) {
            lua_pop(L, 1);
            lua_pushstring(L, firstline ? PROMPT : PROMPT2);
        }
        else {
            luaL_tolstring(L, -1, NULL);
            lua_remove(L, -2);
        }
        prompt = lua_tostring(L, -1);
    }
    host_interrupted = 0;
    host_catch_sigint(1);
#ifdef AVA_USE_READLINE
    if (interactive)
        got = host_readline(L, prompt);
    else
#endif
        got = host_getline(L, prompt);
    host_catch_sigint(0);
    if (prompt != NULL)
        lua_remove(L, got == LINE_OK ? -2 : -1);
    if (got == LINE_OK && firstline && lua_tostring(L, -1)[0] == '=') {
        /* "=expr", as in Lua 5.2 */
        lua_pushfstring(L, "return %s", lua_tostring(L, -1) + 1);
        lua_remove(L, -2);
    }
    return got;
}

/* A syntax error that ends at "<eof>" means: the chunk goes on. */
static int host_incomplete(lua_State *L, int status) {
    if (status == LUA_ERRSYNTAX) {
        size_t len;
        const char *msg = lua_tolstring(L, -1, &len);
        return len >= MARKLEN && strcmp(msg + len - MARKLEN, EOFMARK) == 0;
    }
    return 0;
}

/* Tries "return <line>", so that expressions are printed. */
static int host_addreturn(lua_State *L) {
    const char *line = lua_tostring(L, -1);
    const char *retline = lua_pushfstring(L, "return %s;", line);
    int status = luaL_loadbuffer(L, retline, strlen(retline), "=stdin");
    if (status == LUA_OK) {
        lua_remove(L, -2); /* the modified line */
        host_saveline(line);
    }
    else
        lua_pop(L, 2); /* the error and the modified line */
    return status;
}

/* Reads more lines until the chunk is complete (or wrong for good). */
static int host_multiline(lua_State *L) {
    for (;;) {
        size_t len;
        const char *chunk = lua_tolstring(L, 1, &len);
        int status = luaL_loadbuffer(L, chunk, len, "=stdin");
        int got;
        if (!host_incomplete(L, status)) {
            host_saveline(chunk);
            return status;
        }
        got = host_pushline(L, 0);
        if (got == LINE_CANCEL) {
            lua_settop(L, 1);
            return REPL_CANCEL;
        }
        if (got == LINE_EOF) { /* report the "<eof>" error */
            host_saveline(chunk);
            return status;
        }
        lua_remove(L, -2); /* the "<eof>" error */
        lua_pushliteral(L, "\n");
        lua_insert(L, -2);
        lua_concat(L, 3);
    }
}

/* Leaves the compiled chunk (or its error) alone on the stack. */
static int host_loadline(lua_State *L) {
    int status;
    lua_settop(L, 0);
    status = host_pushline(L, 1);
    if (status != LINE_OK)
        return status == LINE_EOF ? REPL_EOF : REPL_CANCEL;
    if ((status = host_addreturn(L)) != LUA_OK)
        status = host_multiline(L);
    lua_remove(L, 1); /* the line */
    return status;
}

/* Prints the values on the stack with print, hence with tostring. */
static void host_print(lua_State *L) {
    int n = lua_gettop(L);
    if (n > 0) {
        luaL_checkstack(L, LUA_MINSTACK, "too many results to print");
        lua_getglobal(L, "print");
        lua_insert(L, 1);
        host_report(L, host_docall(L, n, 0));
    }
}

void host_repl(lua_State *L) {
    int status;
    const char *progname = host_progname;
    interactive = isatty(STDIN_FILENO);
    host_interactive_globals(L);
#ifdef AVA_USE_READLINE
    if (interactive)
        host_readline_init(L);
#endif
    host_progname = NULL; /* "stdin:1: ..." needs no program name */
    while ((status = host_loadline(L)) != REPL_EOF) {
        if (status == REPL_CANCEL)
            continue;
        if (status == LUA_OK)
            status = host_docall(L, 0, LUA_MULTRET);
        if (status == LUA_OK)
            host_print(L);
        else {
            if (interactive && host_interrupted) /* after the echoed ^C */
                fputc('\n', stderr);
            host_report(L, status);
        }
    }
    lua_settop(L, 0);
    if (interactive)
        fputc('\n', stdout);
    fflush(stdout);
    free(getline_buf); /* so that valgrind sees nothing left (issue 6) */
    getline_buf = NULL;
    getline_size = 0;
#ifdef AVA_USE_READLINE
    if (interactive)
        clear_history();
#endif
    host_progname = progname;
}
