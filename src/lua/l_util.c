/* avashear: helpers shared by the binding: classes, options, callbacks, errors. */
#include <math.h>
#include <string.h>

#include "l_util.h"

/* ====================================================================== */
/* classes                                                                */
/* ====================================================================== */

const char l_slope_name[] = "avashear.Slope";
const char l_rheology_name[] = "avashear.Rheology";
const char l_rke_name[] = "avashear.Rke";
const char l_profile_name[] = "avashear.Profile";
const char l_column_name[] = "avashear.Column";

int l_newmetatable(lua_State *L, const char *tname)
{
    int fresh = luaL_newmetatable(L, tname);

    lua_pushvalue(L, -1);
    lua_rawsetp(L, LUA_REGISTRYINDEX, tname);
    return fresh;
}

void *l_testudata(lua_State *L, int idx, const char *tname)
{
    void *p = lua_touserdata(L, idx);
    int same;

    if (p == NULL || !lua_getmetatable(L, idx))
        return NULL;
    lua_rawgetp(L, LUA_REGISTRYINDEX, tname);
    same = lua_rawequal(L, -1, -2);
    lua_pop(L, 2);
    return same ? p : NULL;
}

void *l_checkudata(lua_State *L, int idx, const char *tname)
{
    void *p = l_testudata(L, idx, tname);

    if (p == NULL)
        luaL_typeerror(L, idx, tname);
    return p;
}

void l_setmetatable(lua_State *L, const char *tname)
{
    lua_rawgetp(L, LUA_REGISTRYINDEX, tname);
    lua_setmetatable(L, -2);
}

void l_newclass(lua_State *L, const char *tname, const luaL_Reg *meta,
                const luaL_Reg *methods, lua_CFunction index)
{
    l_newmetatable(L, tname);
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
        if ((p = l_testudata(L, idx, names[i])) != NULL)
            return p;
    return NULL;
}

void l_object_fields(lua_State *L, int idx)
{
    const l_object *o = lua_touserdata(L, idx);

    idx = lua_absindex(L, idx);
    if (lua_getiuservalue(L, idx, 1) == LUA_TNIL && o->fields != NULL) {
        lua_pop(L, 1);
        o->fields(L, o);
        lua_pushvalue(L, -1);
        lua_setiuservalue(L, idx, 1);
    }
}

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
    l_object_fields(L, 1);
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
    l_object_fields(L, 1);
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
 * option names, types and units live in avashear/options.lua.  Its common
 * case, a table of known names with values of the plain types, is checked
 * here first, in one pass over the table that also stores the numbers a
 * constructor asked for, from a compiled copy of the spec.  The C check
 * only says "fine" or "not sure"; every message comes from the Lua
 * checker, so there is one of each.
 *
 * A compiled spec is a table: option name -> code (type, required, the
 * option's position in the spec and the index + 1 of the constructor's
 * number field it fills, 0 for none); [0] = the number of required
 * options; [position] = the set of allowed words of a string option; [-1]
 * = the field list it was compiled for (light userdata).  It is kept in
 * the registry under the address of the name, which must be a string
 * constant (each caller passes a literal or a static table's entry). */

enum {                        /* option types the C check knows */
    L_OPT_NUMBER = 1, L_OPT_COUNT, L_OPT_STRING, L_OPT_WORD, L_OPT_FUNCTION,
    L_OPT_BOOLEAN, L_OPT_SLOPE, L_OPT_RHEOLOGY, L_OPT_RKE, L_OPT_PROFILE,
    L_OPT_LIST, L_OPT_OTHER   /* other: only the Lua checker can tell */
};
#define L_OPT_TYPE 0xff
#define L_OPT_REQUIRED 0x100
#define L_OPT_POS(code) (((code) >> 9) & 0x3ff)
#define L_OPT_FIELD(code) ((code) >> 19)

static int l_opttype(const char *type, int has_values)
{
    static const char *const names[] = {
        "number", "count", "string", "", "function", "boolean", "slope",
        "rheology", "rke", "profile", "list", NULL
    };
    int i;

    for (i = 0; names[i] != NULL; i++)
        if (names[i][0] != '\0' && strcmp(type, names[i]) == 0)
            return i + 1 == L_OPT_STRING && has_values ? L_OPT_WORD : i + 1;
    return L_OPT_OTHER;
}

/* The index + 1 of the field named like the option at o (name on top of
 * the stack), 0 if none or if the types do not match. */
static int l_optfield(lua_State *L, int type, const l_field *fields,
                      int nfields)
{
    const char *name = lua_tostring(L, -1);
    int k;

    for (k = 0; k < nfields; k++)
        if (strcmp(name, fields[k].name) == 0) {
            const char *t = fields[k].tname;
            int object = t == L_SLOPE ? L_OPT_SLOPE
                         : t == L_RHEOLOGY ? L_OPT_RHEOLOGY
                         : t == L_RKE ? L_OPT_RKE
                         : t == L_PROFILE ? L_OPT_PROFILE : -1;
            int match = fields[k].kind == 'z' ? type == L_OPT_COUNT
                        : fields[k].kind == 'u' ? type == object
                        : type == L_OPT_NUMBER;
            return match ? k + 1 : 0;
        }
    return 0;
}

/* Pushes the compiled spec of `name` from core._options[name].options, or
 * returns 0 (nothing pushed) if there is no such spec. */
static int l_spec_compile(lua_State *L, const char *name,
                          const l_field *fields, int nfields)
{
    int top = lua_gettop(L), list = top + 3, spec = top + 4, n, i, nreq = 0;

    if (lua_getfield(L, lua_upvalueindex(1), "_options") != LUA_TTABLE
        || lua_getfield(L, -1, name) != LUA_TTABLE
        || lua_getfield(L, -1, "options") != LUA_TTABLE) {
        lua_settop(L, top);
        return 0;
    }
    n = (int)lua_rawlen(L, list);
    if (n > 1000) {
        lua_settop(L, top);
        return 0;
    }
    lua_createtable(L, 1, n + 1);
    for (i = 1; i <= n; i++) {
        int o = spec + 1, type, values, code;

        if (lua_rawgeti(L, list, i) != LUA_TTABLE) {
            lua_settop(L, top);         /* a malformed spec: Lua decides */
            return 0;
        }
        values = lua_getfield(L, o, "values") == LUA_TTABLE;
        lua_getfield(L, o, "type");
        type = lua_type(L, -1) == LUA_TSTRING
               ? l_opttype(lua_tostring(L, -1), values) : L_OPT_OTHER;
        lua_pop(L, 1);
        code = type | (i << 9);
        lua_getfield(L, o, "required");
        if (lua_toboolean(L, -1)) {
            code |= L_OPT_REQUIRED;
            nreq++;
        }
        lua_pop(L, 1);
        if (type == L_OPT_WORD) {         /* the set of allowed words */
            int k, nv = (int)lua_rawlen(L, o + 1);

            lua_createtable(L, 0, nv);
            for (k = 1; k <= nv; k++) {
                lua_rawgeti(L, o + 1, k);
                lua_pushboolean(L, 1);
                lua_rawset(L, -3);
            }
            lua_rawseti(L, spec, i);
        }
        if (lua_getfield(L, o, "name") != LUA_TSTRING) {
            lua_settop(L, top);
            return 0;
        }
        code |= l_optfield(L, type, fields, nfields) << 19;
        lua_pushinteger(L, code);
        lua_rawset(L, spec);
        lua_settop(L, spec);
    }
    lua_pushinteger(L, nreq);
    lua_rawseti(L, spec, 0);
    lua_pushlightuserdata(L, (void *)fields);
    lua_rawseti(L, spec, -1);
    lua_replace(L, top + 1);
    lua_settop(L, top + 1);
    return 1;
}

/* Pushes the compiled spec of `name` for `fields` (compiled on first use),
 * or returns 0 (nothing pushed) before avashear/init.lua ran. */
static int l_spec_push(lua_State *L, const char *name, const l_field *fields,
                       int nfields)
{
    if (lua_rawgetp(L, LUA_REGISTRYINDEX, name) == LUA_TTABLE) {
        int same = lua_rawgeti(L, -1, -1) == LUA_TLIGHTUSERDATA
                   && lua_touserdata(L, -1) == (void *)fields;

        lua_pop(L, 1);
        if (same)
            return 1;
        lua_pop(L, 1);
        return 0;                       /* another field list: no fast path */
    }
    lua_pop(L, 1);
    if (!l_spec_compile(L, name, fields, nfields))
        return 0;
    lua_pushvalue(L, -1);
    lua_rawsetp(L, LUA_REGISTRYINDEX, name);
    return 1;
}

/* 1 if the value at v is certainly fine for an option of this code. */
static int l_optvalue_ok(lua_State *L, int v, int code, int spec)
{
    int isnum, ok;
    lua_Integer n, i, count;

    switch (code & L_OPT_TYPE) {
    case L_OPT_NUMBER:
        return lua_type(L, v) == LUA_TNUMBER;
    case L_OPT_COUNT:
        if (lua_type(L, v) != LUA_TNUMBER)
            return 0;
        n = lua_tointegerx(L, v, &isnum);
        return isnum && n >= 0;
    case L_OPT_STRING:
        return lua_type(L, v) == LUA_TSTRING;
    case L_OPT_WORD:
        if (lua_type(L, v) != LUA_TSTRING)
            return 0;
        lua_rawgeti(L, spec, L_OPT_POS(code));
        lua_pushvalue(L, v);
        ok = lua_rawget(L, -2) != LUA_TNIL;
        lua_pop(L, 2);
        return ok;
    case L_OPT_FUNCTION:
        return lua_type(L, v) == LUA_TFUNCTION;
    case L_OPT_BOOLEAN:
        return lua_type(L, v) == LUA_TBOOLEAN;
    case L_OPT_SLOPE:
        return l_testudata(L, v, L_SLOPE) != NULL;
    case L_OPT_RHEOLOGY:
        return l_testudata(L, v, L_RHEOLOGY) != NULL;
    case L_OPT_RKE:
        return l_testudata(L, v, L_RKE) != NULL;
    case L_OPT_PROFILE:
        return l_testudata(L, v, L_PROFILE) != NULL;
    case L_OPT_LIST:
        /* A plain sequence of numbers; with a metatable, # and [] may
         * differ from the raw ones: the Lua checker decides. */
        if (lua_type(L, v) != LUA_TTABLE)
            return 0;
        if (lua_getmetatable(L, v)) {
            lua_pop(L, 1);
            return 0;
        }
        n = (lua_Integer)lua_rawlen(L, v);
        count = 0;
        lua_pushnil(L);
        while (lua_next(L, v)) {
            lua_pop(L, 1);
            count++;
        }
        if (count != n)
            return 0;
        for (i = 1; i <= n; i++) {
            ok = lua_rawgeti(L, v, i) == LUA_TNUMBER;
            lua_pop(L, 1);
            if (!ok)
                return 0;
        }
        return 1;
    default:
        return 0;
    }
}

/* One pass over the table at t: 1 if it certainly passes the Lua checker
 * with spec, storing the fields given into base and their bits in *given;
 * 0 if not sure. */
static int l_opts_read(lua_State *L, int t, int spec, const l_field *fields,
                       void *base, unsigned *given)
{
    lua_Integer required, seen = 0;

    lua_rawgeti(L, spec, 0);
    required = lua_tointeger(L, -1);
    lua_pop(L, 1);
    lua_pushnil(L);
    while (lua_next(L, t)) {
        int code, f;

        if (lua_type(L, -2) != LUA_TSTRING) {
            lua_pop(L, 2);
            return 0;
        }
        lua_pushvalue(L, -2);
        if (lua_rawget(L, spec) != LUA_TNUMBER) {
            lua_pop(L, 3);
            return 0;
        }
        code = (int)lua_tointeger(L, -1);
        lua_pop(L, 1);
        if (!l_optvalue_ok(L, lua_gettop(L), code, spec)) {
            lua_pop(L, 2);
            return 0;
        }
        if ((f = L_OPT_FIELD(code)) > 0) {
            char *field = (char *)base + fields[f - 1].offset;

            if (fields[f - 1].kind == 'z') {
                size_t v = (size_t)lua_tointeger(L, -1);
                memcpy(field, &v, sizeof v);
            } else if (fields[f - 1].kind == 'u') {
                int slot;
                memcpy(&slot, field, sizeof slot);
                lua_copy(L, -1, slot);
            } else {
                double v = (double)lua_tonumber(L, -1);
                memcpy(field, &v, sizeof v);
            }
            *given |= 1u << (f - 1);
        }
        if (code & L_OPT_REQUIRED)
            seen++;
        lua_pop(L, 1);
    }
    return seen == required;
}

unsigned l_readopts(lua_State *L, int arg, const char *name,
                    const l_field *fields, int nfields, void *base)
{
    unsigned given = 0;
    int k;

    arg = lua_absindex(L, arg);
    if (lua_isnoneornil(L, arg)) {      /* f() means f{} */
        if (lua_gettop(L) < arg)
            lua_settop(L, arg);
        lua_newtable(L);
        lua_replace(L, arg);
    }
    if (lua_type(L, arg) == LUA_TTABLE
        && l_spec_push(L, name, fields, nfields)) {
        int ok = l_opts_read(L, arg, lua_gettop(L), fields, base, &given);

        lua_pop(L, 1);
        if (ok)
            return given;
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
    /* The checker passed what the one pass was not sure of: read by name. */
    given = 0;
    for (k = 0; k < nfields; k++) {
        char *field = (char *)base + fields[k].offset;
        int got;

        if (fields[k].kind == 'z') {
            size_t v;
            if ((got = l_optcount(L, arg, fields[k].name, &v)))
                memcpy(field, &v, sizeof v);
        } else if (fields[k].kind == 'u') {
            int slot;
            lua_pushstring(L, fields[k].name);
            if ((got = lua_rawget(L, arg) != LUA_TNIL)) {
                if (l_testudata(L, -1, fields[k].tname) == NULL)
                    luaL_error(L, "avashear: %s expected for field '%s', got %s",
                               fields[k].tname, fields[k].name,
                               luaL_typename(L, -1));
                memcpy(&slot, field, sizeof slot);
                lua_copy(L, -1, slot);
            }
            lua_pop(L, 1);
        } else {
            double v;
            if ((got = l_optnumber(L, arg, fields[k].name, &v)))
                memcpy(field, &v, sizeof v);
        }
        if (got)
            given |= 1u << k;
    }
    return given;
}

void l_checkopts(lua_State *L, int arg, const char *name)
{
    l_readopts(L, arg, name, NULL, 0, NULL);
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

static const char L_GUARD[] = "avashear.Guard";

typedef struct l_guard {
    int n;
    l_callback *cb[2];
    l_callback saved[2];
} l_guard;

static int l_guard_close(lua_State *L)
{
    l_guard *g = l_checkudata(L, 1, L_GUARD);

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

    l_newmetatable(L, L_GUARD);
    luaL_setfuncs(L, meta, 0);
    lua_pop(L, 1);
}

int l_guard_push(lua_State *L)
{
    l_guard *g = lua_newuserdatauv(L, sizeof *g, 2);

    g->n = 0;
    l_setmetatable(L, L_GUARD);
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

const char l_interrupt_key[] = "avashear.interrupt";

volatile const int *l_interrupt(lua_State *L)
{
    volatile const int *flag;

    lua_rawgetp(L, LUA_REGISTRYINDEX, l_interrupt_key);
    flag = lua_touserdata(L, -1);
    lua_pop(L, 1);
    return flag;
}

int l_failure_message(lua_State *L, const char *fname, const char *ctx,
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
        lua_pushfstring(L, "%s: %s", fname, msg);
        return L_FAIL_RETURN;
    case AVA_EINTR:
        lua_pushliteral(L, "interrupted");
        return L_FAIL_INTERRUPT;
    case AVA_ECALLBACK: {
        /* Ctrl-C inside a Lua callback surfaces as the callback's error;
         * it is an interrupt, and says so unchanged. */
        volatile const int *flag = l_interrupt(L);
        if (flag != NULL && *flag) {
            lua_pushliteral(L, "interrupted");
            return L_FAIL_INTERRUPT;
        }
    }
        if (detail != NULL) {
            lua_pushfstring(L, "%s: %s\n%s", fname, msg, detail);
            return L_FAIL_RAISE;
        }
        /* fall through */
    default:
        lua_pushfstring(L, "%s: %s", fname, msg);
        return L_FAIL_RAISE;
    }
}

int l_failure(lua_State *L, const char *fname, const char *ctx,
              const ava_error *err, const char *detail)
{
    switch (l_failure_message(L, fname, ctx, err, detail)) {
    case L_FAIL_RETURN:
        luaL_pushfail(L);
        lua_insert(L, -2);
        return 2;
    case L_FAIL_INTERRUPT:
        return lua_error(L);
    default:                    /* where the error happened, as luaL_error */
        luaL_where(L, 1);
        lua_insert(L, -2);
        lua_concat(L, 2);
        return lua_error(L);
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
