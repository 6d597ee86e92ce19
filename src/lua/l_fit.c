/* avashear: core.fit, the C half of ava.fit (avashear/fit.lua is the other). */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "l_util.h"

/* ---- reading ------------------------------------------------------------
 * avashear/fit.lua has checked the options (names, types, data lengths)
 * and turned a CSV file into lists, so these only translate; a wrong type
 * here means a caller went around ava.fit, and gets a plain error. */

/* The parameter index of the string at idx, which must be one. */
static int l_fit_param(lua_State *L, int idx, const char *where)
{
    const char *name = lua_tostring(L, idx);
    int p = name != NULL && lua_type(L, idx) == LUA_TSTRING
            ? ava_fit_param_lookup(name) : -1;

    if (p < 0)
        luaL_error(L, "ava.fit: %s: '%s' is not a parameter", where,
                   name != NULL ? name : luaL_typename(L, idx));
    return p;
}

static double l_fit_number(lua_State *L, int idx, const char *what,
                           const char *name)
{
    int isnum;
    lua_Number x = lua_tonumberx(L, idx, &isnum);

    if (!isnum || lua_type(L, idx) != LUA_TNUMBER)
        luaL_error(L, "ava.fit: %s.%s must be a number, got %s", what, name,
                   luaL_typename(L, idx));
    return (double)x;
}

/* free = {names}: the order of the result's lists. */
static void l_fit_free(lua_State *L, int t, ava_fit_options *o)
{
    lua_Integer i, n;

    lua_getfield(L, t, "free");
    n = lua_istable(L, -1) ? (lua_Integer)lua_rawlen(L, -1) : 0;
    if (n < 1 || n > AVA_FIT_NPARAMS)
        luaL_error(L, "ava.fit: free must list 1 to %d parameter names",
                   AVA_FIT_NPARAMS);
    o->nfree = (int)n;
    for (i = 0; i < n; i++) {
        lua_rawgeti(L, -1, i + 1);
        o->free[i] = l_fit_param(L, -1, "free");
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
}

static int l_fit_isfree(const ava_fit_options *o, int p)
{
    int k;

    for (k = 0; k < o->nfree; k++)
        if (o->free[k] == p)
            return 1;
    return 0;
}

/* start = {name = x}, bounds = {name = {lower, upper}}: only for free
 * parameters (a start for a fixed one is a mistake, not a no-op). */
static void l_fit_starts(lua_State *L, int t, ava_fit_options *o)
{
    static const char *const keys[] = {"start", "bounds"};
    int k, p;

    for (k = 0; k < 2; k++) {
        if (lua_getfield(L, t, keys[k]) != LUA_TTABLE) {
            lua_pop(L, 1);
            continue;
        }
        lua_pushnil(L);
        while (lua_next(L, -2)) {
            p = l_fit_param(L, -2, keys[k]);
            if (!l_fit_isfree(o, p))
                luaL_error(L, "ava.fit: %s.%s is given but %s is not in free",
                           keys[k], ava_fit_param_name(p), ava_fit_param_name(p));
            if (k == 0)
                o->start[p] = l_fit_number(L, -1, "start", ava_fit_param_name(p));
            else {
                if (!lua_istable(L, -1))
                    luaL_error(L, "ava.fit: bounds.%s must be a pair {lower, upper}",
                               ava_fit_param_name(p));
                lua_rawgeti(L, -1, 1);
                o->lower[p] = l_fit_number(L, -1, "bounds", ava_fit_param_name(p));
                lua_rawgeti(L, -2, 2);
                o->upper[p] = l_fit_number(L, -1, "bounds", ava_fit_param_name(p));
                lua_pop(L, 2);
            }
            lua_pop(L, 1);
        }
        lua_pop(L, 1);
    }
    /* The engine refuses this too, but names the options less plainly. */
    for (k = 0; k < o->nfree; k++) {
        const char *unit;
        char text[3][32];

        p = o->free[k];
        if (isnan(o->start[p]) ||
            (o->start[p] > o->lower[p] && o->start[p] < o->upper[p]))
            continue;
        unit = ava_fit_param_unit(p);
        snprintf(text[0], sizeof text[0], "%.14g", o->start[p]);
        snprintf(text[1], sizeof text[1], "%.14g", o->lower[p]);
        snprintf(text[2], sizeof text[2], "%.14g", o->upper[p]);
        luaL_error(L, "ava.fit: start.%s = %s%s%s is not strictly inside "
                   "bounds.%s = [%s, %s]%s%s", ava_fit_param_name(p), text[0],
                   *unit ? " " : "", unit, ava_fit_param_name(p), text[1],
                   text[2], *unit ? " " : "", unit);
    }
}

/* Copies the list data[key] (n numbers) into x. */
static void l_fit_column(lua_State *L, int data, const char *key, double *x,
                         size_t n)
{
    size_t i;

    lua_getfield(L, data, key);
    for (i = 0; i < n; i++) {
        int isnum;

        lua_rawgeti(L, -1, (lua_Integer)i + 1);
        x[i] = (double)lua_tonumberx(L, -1, &isnum);
        if (!isnum || lua_type(L, -1) != LUA_TNUMBER)
            luaL_error(L, "ava.fit: data.%s[%I] must be a number, got %s",
                       key, (lua_Integer)i + 1, luaL_typename(L, -1));
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
}

/* The data as a userdata of 5 n doubles, left on the stack: z, u, sigma,
 * and room for the residuals and the fitted values. */
static double *l_fit_data(lua_State *L, int t, ava_data *d)
{
    size_t n;
    double *x;
    int data, has_sigma;

    if (lua_getfield(L, t, "data") != LUA_TTABLE)
        luaL_error(L, "ava.fit: data must be a table {z =, u =, sigma =}");
    data = lua_gettop(L);
    lua_getfield(L, data, "z");
    n = lua_istable(L, -1) ? (size_t)lua_rawlen(L, -1) : 0;
    lua_getfield(L, data, "u");
    if (!lua_istable(L, -1) || (size_t)lua_rawlen(L, -1) != n)
        luaL_error(L, "ava.fit: data.z and data.u must be lists of one length");
    has_sigma = lua_getfield(L, data, "sigma") != LUA_TNIL;
    if (has_sigma && (!lua_istable(L, -1) || (size_t)lua_rawlen(L, -1) != n))
        luaL_error(L, "ava.fit: data.sigma must be a list as long as data.z");
    lua_pop(L, 3);
    if (n > SIZE_MAX / (5 * sizeof(double)))
        luaL_error(L, "ava.fit: not enough memory for %I data points",
                   (lua_Integer)n);
    x = lua_newuserdatauv(L, 5 * n * sizeof(double) + 1, 0);
    l_fit_column(L, data, "z", x, n);
    l_fit_column(L, data, "u", x + n, n);
    if (has_sigma)
        l_fit_column(L, data, "sigma", x + 2 * n, n);
    lua_remove(L, data);
    d->n = n;
    d->z = x;
    d->u = x + n;
    d->sigma = has_sigma ? x + 2 * n : NULL;
    return x;
}

/* ---- the result ----------------------------------------------------------- */

static void l_fit_list(lua_State *L, const char *key, const double *x,
                       size_t n)
{
    size_t i;

    lua_createtable(L, n < INT_MAX ? (int)n : 0, 0);
    for (i = 0; i < n; i++) {
        lua_pushnumber(L, (lua_Number)x[i]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
    lua_setfield(L, -2, key);
}

/* {name = x[k]} over the free parameters. */
static void l_fit_byname(lua_State *L, const char *key, const ava_fit_result *r,
                         const double *x)
{
    int k;

    lua_createtable(L, 0, r->nfree);
    for (k = 0; k < r->nfree; k++) {
        lua_pushnumber(L, (lua_Number)x[k]);
        lua_setfield(L, -2, ava_fit_param_name(r->free[k]));
    }
    lua_setfield(L, -2, key);
}

static void l_fit_matrix(lua_State *L, const char *key, int n,
                         const double m[AVA_FIT_NPARAMS][AVA_FIT_NPARAMS])
{
    int i, j;

    lua_createtable(L, n, 0);
    for (i = 0; i < n; i++) {
        lua_createtable(L, n, 0);
        for (j = 0; j < n; j++) {
            lua_pushnumber(L, (lua_Number)m[i][j]);
            lua_rawseti(L, -2, j + 1);
        }
        lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, key);
}

/* The result as a plain table; avashear/fit.lua adds the fitted profile
 * and the metatable. */
static void l_fit_push(lua_State *L, const ava_fit_result *r,
                       const ava_data *d, const double *residuals,
                       const double *fitted)
{
    int k;

    lua_createtable(L, 0, 24);
    lua_createtable(L, r->nfree, 0);
    for (k = 0; k < r->nfree; k++) {
        lua_pushstring(L, ava_fit_param_name(r->free[k]));
        lua_rawseti(L, -2, k + 1);
    }
    lua_setfield(L, -2, "free");
    l_fit_byname(L, "values", r, r->values);
    l_fit_byname(L, "errors", r, r->errors);
    lua_createtable(L, 0, r->nfree);
    for (k = 0; k < r->nfree; k++) {
        lua_pushstring(L, ava_fit_param_unit(r->free[k]));
        lua_setfield(L, -2, ava_fit_param_name(r->free[k]));
    }
    lua_setfield(L, -2, "units");
    l_fit_matrix(L, "covariance", r->nfree, r->covariance);
    l_fit_matrix(L, "correlation", r->nfree, r->correlation);
    lua_pushnumber(L, (lua_Number)r->chi2);
    lua_setfield(L, -2, "chi2");
    lua_pushnumber(L, (lua_Number)r->reduced_chi2);
    lua_setfield(L, -2, "reduced_chi2");
    lua_pushnumber(L, (lua_Number)r->r_squared);
    lua_setfield(L, -2, "goodness_of_fit");
    lua_pushnumber(L, (lua_Number)r->rcond);
    lua_setfield(L, -2, "rcond");
    lua_pushinteger(L, (lua_Integer)r->iterations);
    lua_setfield(L, -2, "iterations");
    lua_pushinteger(L, (lua_Integer)r->evaluations);
    lua_setfield(L, -2, "evaluations");
    lua_pushboolean(L, r->converged);
    lua_setfield(L, -2, "converged");
    lua_pushboolean(L, r->identifiable);
    lua_setfield(L, -2, "identifiable");
    if (r->warning[0] != '\0') {
        lua_pushstring(L, r->warning);
        lua_setfield(L, -2, "warning");
    }
    lua_pushstring(L, r->message);
    lua_setfield(L, -2, "message");
    lua_pushinteger(L, (lua_Integer)d->n);
    lua_setfield(L, -2, "points");
    lua_pushboolean(L, d->sigma != NULL);
    lua_setfield(L, -2, "weighted");
    l_fit_list(L, "residuals", residuals, d->n);
    l_fit_list(L, "fitted", fitted, d->n);
    lua_createtable(L, 0, 3);
    l_fit_list(L, "z", d->z, d->n);
    l_fit_list(L, "u", d->u, d->n);
    if (d->sigma != NULL)
        l_fit_list(L, "sigma", d->sigma, d->n);
    lua_setfield(L, -2, "data");
}

/* ---- entry points ----------------------------------------------------------- */

/* core.fit{slope =, rheology =, rke =, slip =, policy =, tolerance =,
 * data = {z =, u =, sigma =}, free =, start =, bounds =, max_iterations =}:
 * the result table, or nil, message and the last iterate's table. */
int l_fit(lua_State *L)
{
    l_problem lp;
    ava_fit_options o = ava_fit_options_defaults();
    ava_fit_result r;
    ava_data d;
    ava_error err;
    double *x;
    int st;

    l_problem_read(L, 1, "fit", &lp);
    l_problem_bind(L, &lp);
    l_fit_free(L, 1, &o);
    l_fit_starts(L, 1, &o);
    if (l_optcount(L, 1, "max_iterations", &o.max_iterations) &&
        o.max_iterations < 1)
        return luaL_error(L, "ava.fit: max_iterations = 0 is outside [1, inf)");
    x = l_fit_data(L, 1, &d);
    st = ava_fit(&lp.pb, &d, &o, &r, x + 3 * d.n, x + 4 * d.n, &err);
    if (st == AVA_OK) {
        l_fit_push(L, &r, &d, x + 3 * d.n, x + 4 * d.n);
        return 1;
    }
    /* raises unless it is an honest failure; then nil, message */
    l_problem_fail(L, &lp, "ava.fit", &err);
    if (st != AVA_ENOCONV)
        return 2;
    l_fit_push(L, &r, &d, x + 3 * d.n, x + 4 * d.n);
    return 3;
}

/* The defaults for help: the problem's and the iteration limit. */
int l_fit_defaults(lua_State *L)
{
    ava_fit_options o = ava_fit_options_defaults();

    l_problem_defaults(L);
    lua_pushinteger(L, (lua_Integer)o.max_iterations);
    lua_setfield(L, -2, "max_iterations");
    return 1;
}

/* core.fit_parameters: {{name =, unit =}, ...} in the engine's order, the
 * one list of what can be freed (avashear/options.lua reads it). */
void l_fit_parameters(lua_State *L)
{
    int p;

    lua_createtable(L, AVA_FIT_NPARAMS, 0);
    for (p = 0; p < AVA_FIT_NPARAMS; p++) {
        lua_createtable(L, 0, 2);
        lua_pushstring(L, ava_fit_param_name(p));
        lua_setfield(L, -2, "name");
        lua_pushstring(L, ava_fit_param_unit(p));
        lua_setfield(L, -2, "unit");
        lua_rawseti(L, -2, p + 1);
    }
}
