/* avashear: helpers shared by the binding: classes, options, callbacks, errors. */
#include <math.h>
#include <string.h>

#include "l_util.h"

/* ====================================================================== */
/* classes                                                                */
/* ====================================================================== */

void l_newclass(lua_State *L, const char *tname, const luaL_Reg *meta,
                const luaL_Reg *methods, lua_CFunction index)
{
    luaL_newmetatable(L, tname);
    luaL_setfuncs(L, meta, 0);
    lua_newtable(L);
    luaL_setfuncs(L, methods, 0);
    lua_pushvalue(L, -1);
    if (index != NULL)
        lua_pushcclosure(L, index, 1);
    lua_setfield(L, -3, "__index");
    lua_remove(L, -2);                  /* leave only the methods table */
}

void *l_toobject(lua_State *L, int idx)
{
    static const char *const names[] = {L_SLOPE, L_RHEOLOGY, L_RKE};
    size_t i;
    void *p;

    for (i = 0; i < sizeof names / sizeof names[0]; i++)
        if ((p = luaL_testudata(L, idx, names[i])) != NULL)
            return p;
    return NULL;
}

/* Every immutable object's userdata starts with its kind. */
typedef struct l_object {
    const char *kind;
} l_object;

/* Methods first, then "kind", then the resolved options; list values are
 * copied so that changing them cannot pretend to change the object. */
int l_object_index(lua_State *L)
{
    const l_object *o = lua_touserdata(L, 1);

    lua_pushvalue(L, 2);
    if (lua_rawget(L, lua_upvalueindex(1)) != LUA_TNIL)
        return 1;
    if (lua_type(L, 2) == LUA_TSTRING && strcmp(lua_tostring(L, 2), "kind") == 0) {
        lua_pushstring(L, o->kind);
        return 1;
    }
    lua_getiuservalue(L, 1, 1);
    lua_pushvalue(L, 2);
    if (lua_rawget(L, -2) == LUA_TTABLE) {
        int src = lua_gettop(L);

        lua_newtable(L);
        lua_pushnil(L);
        while (lua_next(L, src)) {
            lua_pushvalue(L, -2);
            lua_insert(L, -2);
            lua_rawset(L, -4);
        }
    }
    return 1;
}

/* obj:options(): a copy of the options; the constructor named obj.kind
 * ("slope", "bingham", "rke.table", ...) rebuilds the object from it. */
int l_object_options(lua_State *L)
{
    int t;

    luaL_argexpected(L, l_toobject(L, 1) != NULL, 1,
                     "avashear slope, rheology or R assumption");
    lua_getiuservalue(L, 1, 1);
    t = lua_gettop(L);
    lua_newtable(L);
    lua_pushnil(L);
    while (lua_next(L, t)) {
        lua_pushvalue(L, -2);           /* key */
        lua_pushvalue(L, 1);
        lua_pushvalue(L, -2);
        lua_gettable(L, -2);            /* obj[key] copies lists */
        lua_remove(L, -2);
        lua_rawset(L, -5);
        lua_pop(L, 1);
    }
    return 1;
}

/* ====================================================================== */
/* options                                                                */
/* ====================================================================== */

/* The checker is Lua code (avashear/init.lua sets core._check) because the
 * option names, types and units live in avashear/options.lua. */
void l_checkopts(lua_State *L, int arg, const char *name)
{
    arg = lua_absindex(L, arg);
    if (lua_isnoneornil(L, arg)) {      /* f() means f{} */
        if (lua_gettop(L) < arg)
            lua_settop(L, arg);
        lua_newtable(L);
        lua_replace(L, arg);
    }
    if (lua_getfield(L, lua_upvalueindex(1), "_check") != LUA_TFUNCTION) {
        lua_pop(L, 1);
        lua_getglobal(L, "require");
        lua_pushliteral(L, "avashear");
        lua_call(L, 1, 0);
        if (lua_getfield(L, lua_upvalueindex(1), "_check") != LUA_TFUNCTION)
            luaL_error(L, "avashear.core: no option checker (load the module "
                          "with require \"avashear\")");
    }
    lua_pushstring(L, name);
    lua_pushvalue(L, arg);
    lua_call(L, 2, 0);
}

void l_positional(lua_State *L, int arg, const char *key)
{
    if (lua_istable(L, arg) || lua_isnoneornil(L, arg))
        return;                         /* l_checkopts makes nothing {} */
    lua_createtable(L, 0, 1);
    lua_pushvalue(L, arg);
    lua_setfield(L, -2, key);
    lua_replace(L, arg);
}

/* The checker has run, so a wrong type here means the spec and the C side
 * disagree: report it as plainly as luaposix does. */
static int l_fielderror(lua_State *L, const char *key, const char *expected)
{
    return luaL_error(L, "avashear: %s expected for field '%s', got %s",
                      expected, key, luaL_typename(L, -1));
}

int l_optnumber(lua_State *L, int t, const char *key, double *v)
{
    int isnum;
    lua_Number x;

    lua_pushstring(L, key);
    if (lua_rawget(L, t) == LUA_TNIL) {
        lua_pop(L, 1);
        return 0;
    }
    x = lua_tonumberx(L, -1, &isnum);
    if (!isnum || lua_type(L, -1) != LUA_TNUMBER)
        return l_fielderror(L, key, "number");
    lua_pop(L, 1);
    *v = (double)x;
    return 1;
}

int l_optcount(lua_State *L, int t, const char *key, size_t *v)
{
    int isint;
    lua_Integer x;

    lua_pushstring(L, key);
    if (lua_rawget(L, t) == LUA_TNIL) {
        lua_pop(L, 1);
        return 0;
    }
    x = lua_tointegerx(L, -1, &isint);
    if (!isint || x < 0 || lua_type(L, -1) != LUA_TNUMBER)
        return l_fielderror(L, key, "non-negative integer");
    lua_pop(L, 1);
    *v = (size_t)x;
    return 1;
}

void l_setnumber(lua_State *L, const char *key, double v)
{
    if (isnan(v))
        return;
    lua_pushnumber(L, (lua_Number)v);
    lua_setfield(L, -2, key);
}

/* ====================================================================== */
/* callbacks                                                              */
/* ====================================================================== */

#define L_GUARD "avashear.Guard"

typedef struct l_guard {
    int n;
    l_callback *cb[2];
    l_callback saved[2];
} l_guard;

static int l_guard_close(lua_State *L)
{
    l_guard *g = luaL_checkudata(L, 1, L_GUARD);

    while (g->n > 0) {
        g->n--;
        *g->cb[g->n] = g->saved[g->n];
    }
    return 0;
}

void l_guard_open(lua_State *L)
{
    static const luaL_Reg meta[] = {
        {"__close", l_guard_close},
        {NULL, NULL}
    };

    luaL_newmetatable(L, L_GUARD);
    luaL_setfuncs(L, meta, 0);
    lua_pop(L, 1);
}

int l_guard_push(lua_State *L)
{
    l_guard *g = lua_newuserdatauv(L, sizeof *g, 2);

    g->n = 0;
    luaL_setmetatable(L, L_GUARD);
    lua_toclose(L, -1);
    return lua_gettop(L);
}

/* The guard's user values anchor the objects whose callbacks it restores. */
void l_callback_bind(lua_State *L, int guard, int obj, const char *key,
                     l_callback *cb)
{
    l_guard *g = lua_touserdata(L, guard);

    obj = lua_absindex(L, obj);
    if (g->n == 2)
        luaL_error(L, "avashear: more than two callbacks in one problem");
    lua_pushvalue(L, obj);
    lua_setiuservalue(L, guard, g->n + 1);
    g->cb[g->n] = cb;
    g->saved[g->n] = *cb;
    g->n++;
    lua_getiuservalue(L, obj, 1);
    lua_getfield(L, -1, key);
    lua_remove(L, -2);
    cb->L = L;
    cb->fn = lua_gettop(L);
    lua_pushnil(L);
    cb->err = lua_gettop(L);
}

/* Message handler: the error with a traceback, as lua.c's msghandler. */
static int l_msghandler(lua_State *L)
{
    const char *msg = lua_tostring(L, 1);

    if (msg == NULL) {
        if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING)
            msg = lua_tostring(L, -1);
        else
            msg = lua_pushfstring(L, "(error object is a %s value)",
                                  luaL_typename(L, 1));
    }
    luaL_traceback(L, L, msg, 1);
    return 1;
}

/* Runs under lua_pcall: what (light userdata), the function, its arguments.
 * Checking the result here keeps every allocation inside the protection. */
static int l_callback_run(lua_State *L)
{
    const char *what = lua_touserdata(L, 1);

    lua_call(L, lua_gettop(L) - 2, 1);
    if (lua_type(L, -1) != LUA_TNUMBER)
        return luaL_error(L, "%s: the function returned %s, expected a number",
                          what, luaL_typename(L, -1));
    return 1;
}

/* Called from inside the engine: it must not raise, so everything that
 * can fail runs under lua_pcall and a failure is kept in the error slot. */
int l_callback_call(l_callback *cb, int nargs, const double *args,
                    double *result)
{
    lua_State *L = cb->L;
    int i, base;

    if (L == NULL || !lua_checkstack(L, nargs + 4))
        return 1;
    base = lua_gettop(L);
    lua_pushcfunction(L, l_msghandler);
    lua_pushcfunction(L, l_callback_run);
    lua_pushlightuserdata(L, (void *)cb->what);
    lua_pushvalue(L, cb->fn);
    for (i = 0; i < nargs; i++)
        lua_pushnumber(L, (lua_Number)args[i]);
    if (lua_pcall(L, nargs + 2, 1, base + 1) != LUA_OK) {
        lua_replace(L, cb->err);
        lua_settop(L, base);
        return 1;
    }
    *result = (double)lua_tonumber(L, -1);
    lua_settop(L, base);
    return 0;
}

/* ====================================================================== */
/* engine calls                                                           */
/* ====================================================================== */

volatile const int *l_interrupt(lua_State *L)
{
    volatile const int *flag;

    lua_getfield(L, LUA_REGISTRYINDEX, "avashear.interrupt");
    flag = lua_touserdata(L, -1);
    lua_pop(L, 1);
    return flag;
}

int l_failure(lua_State *L, const char *fname, const char *ctx,
              const ava_error *err, const char *detail)
{
    const char *msg = err->message[0] ? err->message : ava_strerror(err->status);
    size_t n = ctx != NULL ? strlen(ctx) : 0;

    if (n > 0 && strncmp(msg, ctx, n) == 0 && strncmp(msg + n, ": ", 2) == 0)
        msg += n + 2;

    switch (err->status) {
    case AVA_EMPRIME:                   /* refused under policy "error" */
    case AVA_ENOSTEADY:
    case AVA_ENOCONV:
    case AVA_ENOROOT:
        luaL_pushfail(L);
        lua_pushfstring(L, "%s: %s", fname, msg);
        return 2;
    case AVA_EINTR:
        lua_pushliteral(L, "interrupted");
        return lua_error(L);
    case AVA_ECALLBACK: {
        /* Ctrl-C inside a Lua callback surfaces as the callback's error;
         * it is an interrupt, and says so unchanged. */
        volatile const int *flag = l_interrupt(L);
        if (flag != NULL && *flag) {
            lua_pushliteral(L, "interrupted");
            return lua_error(L);
        }
    }
        if (detail != NULL)
            return luaL_error(L, "%s: %s\n%s", fname, msg, detail);
        /* fall through */
    default:
        return luaL_error(L, "%s: %s", fname, msg);
    }
}

int l_push_description(lua_State *L, l_describe_fn fn, const void *obj)
{
    char small[512];
    int n = fn(obj, small, sizeof small);

    if (n < 0)
        n = 0;
    if ((size_t)n < sizeof small)
        lua_pushlstring(L, small, (size_t)n);
    else {                      /* longer than the stack buffer: write again */
        luaL_Buffer b;
        char *s = luaL_buffinitsize(L, &b, (size_t)n + 1);

        fn(obj, s, (size_t)n + 1);
        luaL_pushresultsize(&b, (size_t)n);
    }
    return 1;
}
