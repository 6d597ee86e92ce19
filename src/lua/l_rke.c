/* avashear: the Lua type avashear.Rke (assumptions on R(z)), ava.rke.*. */
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "l_util.h"

/* A new R assumption in the safe state (no type) with room for extra
 * doubles.  fields builds its options table on first use; with fields NULL
 * the table must be on top of the stack and is stored at once. */
static l_rke *l_rke_alloc(lua_State *L, const char *kind, size_t extra,
                          l_fields_fn fields)
{
    l_rke *o;

    if (extra > (SIZE_MAX - sizeof *o) / sizeof(double))
        luaL_error(L, "ava.%s: not enough memory", kind);
    o = lua_newuserdatauv(L, sizeof *o + extra * sizeof(double), 1);
    memset(o, 0, sizeof *o);
    o->kind = kind;
    o->fields = fields;
    l_setmetatable(L, L_RKE);
    if (fields == NULL) {
        lua_insert(L, -2);
        lua_setiuservalue(L, -2, 1);
    }
    return o;
}

/* Validates the new object on top of the stack; leaves it. */
static int l_rke_finish(lua_State *L, l_rke *o, const void *params)
{
    ava_error err;
    char fname[32];

    o->rke.params = params;
    if (ava_rke_check(&o->rke, &err) != AVA_OK) {
        char ctx[32], *dot;

        snprintf(fname, sizeof fname, "ava.%s", o->kind);
        snprintf(ctx, sizeof ctx, "%s", o->kind);   /* engine: "rke table" */
        if ((dot = strchr(ctx, '.')) != NULL)
            *dot = ' ';
        return l_failure(L, fname, ctx, &err, NULL);
    }
    return 1;
}

static void l_pushlist(lua_State *L, const double *x, size_t n)
{
    size_t i;

    lua_createtable(L, n < INT_MAX ? (int)n : 0, 0);
    for (i = 0; i < n; i++) {
        lua_pushnumber(L, (lua_Number)x[i]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
}

static void l_pushbc(lua_State *L, const char *key, const ava_bc *bc)
{
    lua_createtable(L, 0, 1);
    lua_pushnumber(L, (lua_Number)bc->value);
    lua_setfield(L, -2, bc->kind == AVA_BC_VALUE ? "value" : "flux");
    lua_setfield(L, -2, key);
}

static void l_diffusive_fields(lua_State *L, const ava_rke_diffusive_params *p)
{
    lua_createtable(L, 0, 6);
    l_setnumber(L, "alpha", p->alpha);
    l_setnumber(L, "beta", p->beta);
    l_setnumber(L, "diffusivity", p->diffusivity);
    l_pushbc(L, "base", &p->base);
    l_pushbc(L, "top", &p->top);
    lua_pushinteger(L, (lua_Integer)p->cells);
    lua_setfield(L, -2, "cells");
}

static void l_exponential_fields(lua_State *L,
                                 const ava_rke_exponential_params *p)
{
    lua_createtable(L, 0, 2);
    l_setnumber(L, "base", p->base);
    l_setnumber(L, "mean", p->mean);
    l_setnumber(L, "depth", p->depth);
}

/* The options tables, built from the C struct on first use. */
#define L_RKE_OF(obj) ((const l_rke *)(obj))

static void l_none_options(lua_State *L, const l_object *obj)
{
    (void)obj;
    lua_newtable(L);
}

static void l_constant_options(lua_State *L, const l_object *obj)
{
    lua_createtable(L, 0, 1);
    l_setnumber(L, "value", L_RKE_OF(obj)->u.constant.value);
}

static void l_exponential_options(lua_State *L, const l_object *obj)
{
    l_exponential_fields(L, &L_RKE_OF(obj)->u.exponential);
}

static void l_linear_options(lua_State *L, const l_object *obj)
{
    lua_createtable(L, 0, 2);
    l_setnumber(L, "base", L_RKE_OF(obj)->u.linear.base);
    l_setnumber(L, "top", L_RKE_OF(obj)->u.linear.top);
}

static void l_table_options(lua_State *L, const l_object *obj)
{
    const ava_rke_table_params *t = &L_RKE_OF(obj)->u.table;

    lua_createtable(L, 0, 2);
    l_pushlist(L, t->z, t->n);
    lua_setfield(L, -2, "z");
    l_pushlist(L, t->value, t->n);
    lua_setfield(L, -2, "value");
}

static void l_balance_options(lua_State *L, const l_object *obj)
{
    lua_createtable(L, 0, 2);
    l_setnumber(L, "alpha", L_RKE_OF(obj)->u.balance.alpha);
    l_setnumber(L, "beta", L_RKE_OF(obj)->u.balance.beta);
}

static void l_diffusive_options(lua_State *L, const l_object *obj)
{
    l_diffusive_fields(L, &L_RKE_OF(obj)->u.diffusive);
}

/* The numeric options of each kind, as its constructor reads them (and
 * ava.sweep's base form varies them).  base and mean of the exponential
 * exclude each other: giving one unsets the other. */
#define L_RF(type, name, kind, clears) \
    {#name, offsetof(type, name), kind, NULL, clears}
static const l_field l_constant_list[] = {
    L_RF(ava_rke_constant_params, value, 'd', 0),
};
static const l_field l_exponential_list[] = {
    L_RF(ava_rke_exponential_params, base, 'd', 1u << 1),
    L_RF(ava_rke_exponential_params, mean, 'd', 1u << 0),
    L_RF(ava_rke_exponential_params, depth, 'd', 0),
};
static const l_field l_linear_list[] = {
    L_RF(ava_rke_linear_params, base, 'd', 0),
    L_RF(ava_rke_linear_params, top, 'd', 0),
};
static const l_field l_balance_list[] = {
    L_RF(ava_rke_balance_params, alpha, 'd', 0),
    L_RF(ava_rke_balance_params, beta, 'd', 0),
};
static const l_field l_diffusive_list[] = {
    L_RF(ava_rke_diffusive_params, alpha, 'd', 0),
    L_RF(ava_rke_diffusive_params, beta, 'd', 0),
    L_RF(ava_rke_diffusive_params, diffusivity, 'd', 0),
    L_RF(ava_rke_diffusive_params, cells, 'z', 0),
};

int l_rke_vary(const l_rke *o, const l_field **list)
{
    static const struct {
        const ava_rke_type *type;
        const l_field *list;
        int n;
    } kinds[] = {
        {&ava_rke_constant_type, l_constant_list, 1},
        {&ava_rke_exponential_type, l_exponential_list, 3},
        {&ava_rke_linear_type, l_linear_list, 2},
        {&ava_rke_balance_type, l_balance_list, 2},
        {&ava_rke_diffusive_type, l_diffusive_list, 4},
    };
    size_t i;

    for (i = 0; i < sizeof kinds / sizeof kinds[0]; i++)
        if (o->rke.type == kinds[i].type) {
            *list = kinds[i].list;
            return kinds[i].n;
        }
    *list = NULL;
    return 0;
}

/* ---- prescribed R(z) ------------------------------------------------------ */

/* ava.rke.none() */
static int l_rke_none(lua_State *L)
{
    l_rke *o;

    l_checkopts(L, 1, "rke.none");
    o = l_rke_alloc(L, "rke.none", 0, l_none_options);
    o->rke.type = &ava_rke_none_type;
    return l_rke_finish(L, o, NULL);
}

/* ava.rke.constant(R) or ava.rke.constant{value = R} */
static int l_rke_constant(lua_State *L)
{
    ava_rke_constant_params p = {NAN};
    l_rke *o;

    l_positional(L, 1, "value");
    l_readopts(L, 1, "rke.constant", l_constant_list, 1, &p);
    o = l_rke_alloc(L, "rke.constant", 0, l_constant_options);
    o->u.constant = p;
    o->rke.type = &ava_rke_constant_type;
    return l_rke_finish(L, o, &o->u.constant);
}

/* ava.rke.exponential{base = R0 | mean = R_m, depth = z0} */
static int l_rke_exponential(lua_State *L)
{
    ava_rke_exponential_params p = ava_rke_exponential_defaults();
    l_rke *o;

    l_readopts(L, 1, "rke.exponential", l_exponential_list, 3, &p);
    o = l_rke_alloc(L, "rke.exponential", 0, l_exponential_options);
    o->u.exponential = p;
    o->rke.type = &ava_rke_exponential_type;
    return l_rke_finish(L, o, &o->u.exponential);
}

/* ava.rke.linear{base = R(0), top = R(h)} */
static int l_rke_linear(lua_State *L)
{
    ava_rke_linear_params p = {NAN, NAN};
    l_rke *o;

    l_readopts(L, 1, "rke.linear", l_linear_list, 2, &p);
    o = l_rke_alloc(L, "rke.linear", 0, l_linear_options);
    o->u.linear = p;
    o->rke.type = &ava_rke_linear_type;
    return l_rke_finish(L, o, &o->u.linear);
}

/* Copies the list t[key] of n numbers into x. */
static void l_readlist(lua_State *L, int t, const char *key, double *x,
                       size_t n)
{
    size_t i;

    lua_getfield(L, t, key);
    for (i = 0; i < n; i++) {
        lua_rawgeti(L, -1, (lua_Integer)i + 1);
        x[i] = (double)lua_tonumber(L, -1);
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
}

static size_t l_listlen(lua_State *L, int t, const char *key)
{
    size_t n;

    lua_getfield(L, t, key);
    n = lua_istable(L, -1) ? (size_t)lua_rawlen(L, -1) : 0;
    lua_pop(L, 1);
    return n;
}

/* ava.rke.table{z = {...}, value = {...}}: the arrays are copied into the
 * object, which the engine's struct then points to. */
static int l_rke_table(lua_State *L)
{
    size_t n, nv;
    l_rke *o;

    l_checkopts(L, 1, "rke.table");
    n = l_listlen(L, 1, "z");
    nv = l_listlen(L, 1, "value");
    if (n != nv)
        return luaL_error(L, "ava.rke.table: z has %I entries and value has "
                          "%I; they must pair up", (lua_Integer)n,
                          (lua_Integer)nv);
    o = l_rke_alloc(L, "rke.table", 2 * n, l_table_options);
    l_readlist(L, 1, "z", o->data, n);
    l_readlist(L, 1, "value", o->data + n, n);
    o->u.table.n = n;
    o->u.table.z = o->data;
    o->u.table.value = o->data + n;
    o->rke.type = &ava_rke_table_type;
    return l_rke_finish(L, o, &o->u.table);
}

static int l_rke_value(void *ud, double z, double *R)
{
    return l_callback_call(ud, 1, &z, R);
}

/* ava.rke.fn(function(z) return R end) or ava.rke.fn{fn = f, label =} */
static int l_rke_fn(lua_State *L)
{
    ava_rke_callback_params p = {l_rke_value, NULL, NULL};
    l_rke *o;
    int t;

    l_positional(L, 1, "fn");
    l_checkopts(L, 1, "rke.fn");
    lua_createtable(L, 0, 2);
    t = lua_gettop(L);
    lua_getfield(L, 1, "fn");
    lua_setfield(L, t, "fn");
    if (lua_getfield(L, 1, "label") == LUA_TSTRING)
        p.label = lua_tostring(L, -1);  /* anchored in the options table */
    lua_setfield(L, t, "label");
    o = l_rke_alloc(L, "rke.fn", 0, NULL);
    o->cb.what = "R(z) function [J/m^3]";
    p.userdata = &o->cb;
    o->u.callback = p;
    o->rke.type = &ava_rke_callback_type;
    return l_rke_finish(L, o, &o->u.callback);
}

/* ---- self-consistent R ------------------------------------------------------ */

/* ava.rke.balance{alpha =, beta =} */
static int l_rke_balance(lua_State *L)
{
    ava_rke_balance_params p = {NAN, NAN};
    l_rke *o;

    l_readopts(L, 1, "rke.balance", l_balance_list, 2, &p);
    o = l_rke_alloc(L, "rke.balance", 0, l_balance_options);
    o->u.balance = p;
    o->rke.type = &ava_rke_balance_type;
    return l_rke_finish(L, o, &o->u.balance);
}

/* A boundary condition {flux = W/m^2} or {value = J/m^3}. */
static void l_readbc(lua_State *L, int t, const char *key, ava_bc *bc)
{
    int b;

    if (lua_getfield(L, t, key) != LUA_TTABLE) {
        lua_pop(L, 1);
        return;
    }
    b = lua_gettop(L);
    if (l_optnumber(L, b, "value", &bc->value))
        bc->kind = AVA_BC_VALUE;
    else if (l_optnumber(L, b, "flux", &bc->value))
        bc->kind = AVA_BC_FLUX;
    lua_pop(L, 1);
}

/* ava.rke.diffusive{alpha =, beta =, diffusivity =, base =, top =, cells =} */
static int l_rke_diffusive(lua_State *L)
{
    ava_rke_diffusive_params p = ava_rke_diffusive_defaults();
    l_rke *o;

    l_readopts(L, 1, "rke.diffusive", l_diffusive_list, 4, &p);
    l_readbc(L, 1, "base", &p.base);
    l_readbc(L, 1, "top", &p.top);
    o = l_rke_alloc(L, "rke.diffusive", 0, l_diffusive_options);
    o->u.diffusive = p;
    o->rke.type = &ava_rke_diffusive_type;
    return l_rke_finish(L, o, &o->u.diffusive);
}

/* ---- methods ------------------------------------------------------------ */

static int describe(const void *rke, char *buf, size_t size)
{
    return ava_rke_describe(rke, buf, size);
}

static int l_rke_tostring(lua_State *L)
{
    const l_rke *o = l_checkudata(L, 1, L_RKE);

    return l_push_description(L, describe, &o->rke);
}

const luaL_Reg l_rke_funcs[] = {
    {"none", l_rke_none},
    {"constant", l_rke_constant},
    {"exponential", l_rke_exponential},
    {"linear", l_rke_linear},
    {"table", l_rke_table},
    {"fn", l_rke_fn},
    {"balance", l_rke_balance},
    {"diffusive", l_rke_diffusive},
    {NULL, NULL}
};

/* The engine's defaults for ava.rke.<kind> (for the help data). */
int l_rke_defaults(lua_State *L, const char *kind)
{
    if (strcmp(kind, "exponential") == 0) {
        ava_rke_exponential_params p = ava_rke_exponential_defaults();
        l_exponential_fields(L, &p);
        return 1;
    }
    if (strcmp(kind, "diffusive") == 0) {
        ava_rke_diffusive_params p = ava_rke_diffusive_defaults();
        l_diffusive_fields(L, &p);
        return 1;
    }
    return 0;
}

void l_rke_open(lua_State *L)
{
    static const luaL_Reg meta[] = {
        {"__tostring", l_rke_tostring},
        {NULL, NULL}
    };
    static const luaL_Reg methods[] = {
        {"options", l_object_options},
        {NULL, NULL}
    };

    l_newclass(L, L_RKE, meta, methods, l_object_index);
}
