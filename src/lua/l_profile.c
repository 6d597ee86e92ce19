/* avashear: ava.solve, ava.calibrate_angle and the Lua type avashear.Profile. */
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "l_util.h"

static const char *const l_policies[] = {"clip", "allow", "error", NULL};

/* ====================================================================== */
/* problems                                                               */
/* ====================================================================== */

/* l_problem (l_util.h): a problem read from an option table. */

static void *l_checkfield(lua_State *L, int t, const char *key,
                          const char *tname)
{
    void *p;

    lua_getfield(L, t, key);
    if ((p = luaL_testudata(L, -1, tname)) == NULL)
        luaL_error(L, "avashear: %s expected for field '%s', got %s", tname,
                   key, luaL_typename(L, -1));
    return p;
}

void l_problem_read(lua_State *L, int t, l_problem *lp)
{
    const l_slope *s;
    l_rheology *r;
    l_rke *R;
    int ncb = 0;

    lp->pb = ava_problem_defaults();
    lp->errslot[0] = lp->errslot[1] = 0;
    lp->guard = l_guard_push(L);
    lua_createtable(L, 0, 7);
    lp->inputs = lua_gettop(L);

    s = l_checkfield(L, t, "slope", L_SLOPE);
    lp->pb.slope = s->s;
    lua_setfield(L, lp->inputs, "slope");

    r = l_checkfield(L, t, "rheology", L_RHEOLOGY);
    lp->pb.rheology = r->r;
    lua_pushvalue(L, -1);
    lua_setfield(L, lp->inputs, "rheology");
    if (r->r.type == &ava_custom_type) {
        l_callback_bind(L, lp->guard, -1, "stress", &r->cb);
        lp->errslot[ncb++] = r->cb.err;
    }

    lua_getfield(L, t, "rke");
    if (!lua_isnil(L, -1)) {
        R = l_checkfield(L, t, "rke", L_RKE);
        lp->pb.rke = R->rke;
        lua_pushvalue(L, -1);
        lua_setfield(L, lp->inputs, "rke");
        if (R->rke.type == &ava_rke_callback_type) {
            l_callback_bind(L, lp->guard, -1, "fn", &R->cb);
            lp->errslot[ncb++] = R->cb.err;
        }
    }

    l_optnumber(L, t, "slip", &lp->pb.slip);
    l_optcount(L, t, "points", &lp->pb.points);
    l_optnumber(L, t, "tolerance", &lp->pb.tolerance);
    if (lua_getfield(L, t, "policy") == LUA_TSTRING)
        lp->pb.policy = luaL_checkoption(L, -1, NULL, l_policies);
    lua_pop(L, 1);
    lua_pushvalue(L, lp->inputs);
    lua_pushnumber(L, (lua_Number)lp->pb.slip);
    lua_setfield(L, -2, "slip");
    lua_pushinteger(L, (lua_Integer)lp->pb.points);
    lua_setfield(L, -2, "points");
    lua_pushstring(L, lp->pb.policy >= 0 && lp->pb.policy <= 2
                      ? l_policies[lp->pb.policy] : "clip");
    lua_setfield(L, -2, "policy");
    lua_pushnumber(L, (lua_Number)lp->pb.tolerance);
    lua_setfield(L, -2, "tolerance");
    lua_pop(L, 1);

    lp->pb.interrupt = l_interrupt(L);
}

/* A failed engine call: the first callback error, if any, is the detail. */
int l_problem_fail(lua_State *L, const l_problem *lp,
                          const char *fname, const ava_error *err)
{
    const char *detail = NULL;
    int i;

    for (i = 0; i < 2 && detail == NULL; i++)
        if (lp->errslot[i] != 0)
            detail = lua_tostring(L, lp->errslot[i]);
    return l_failure(L, fname, fname + 4, err, detail);
}

int l_problem_defaults(lua_State *L)
{
    ava_problem pb = ava_problem_defaults();

    lua_createtable(L, 0, 4);
    l_setnumber(L, "slip", pb.slip);
    lua_pushinteger(L, (lua_Integer)pb.points);
    lua_setfield(L, -2, "points");
    lua_pushstring(L, l_policies[pb.policy]);
    lua_setfield(L, -2, "policy");
    l_setnumber(L, "tolerance", pb.tolerance);
    return 1;
}

/* ====================================================================== */
/* profiles                                                               */
/* ====================================================================== */

typedef struct l_profile {
    ava_profile *p;           /* NULL once closed */
} l_profile;

/* A new profile of the given capacity; its user value caches the arrays
 * built on first access and holds the inputs and the list of branches. */
static l_profile *l_profile_push(lua_State *L, size_t capacity, int inputs,
                                 int branches, const char *fname)
{
    l_profile *o = lua_newuserdatauv(L, sizeof *o, 1);

    o->p = NULL;
    luaL_setmetatable(L, L_PROFILE);
    lua_createtable(L, 0, 4);
    lua_pushvalue(L, inputs);
    lua_setfield(L, -2, "problem");
    lua_pushvalue(L, branches);
    lua_setfield(L, -2, "branches");
    lua_setiuservalue(L, -2, 1);
    if ((o->p = ava_profile_alloc(capacity)) == NULL)
        luaL_error(L, "%s: not enough memory for %I points", fname,
                   (lua_Integer)capacity);
    /* The arrays (57 bytes a point) live outside the Lua heap, where the
     * collector cannot see them: a loop of solves would let them pile up
     * (31 MB at 10^4 profiles).  Advance the collector by their size. */
    lua_gc(L, LUA_GCSTEP, (int)(capacity * (7 * sizeof(double) + 1) / 1024 + 1));
    return o;
}

static ava_profile *l_checkprofile(lua_State *L, int idx)
{
    l_profile *o = luaL_checkudata(L, idx, L_PROFILE);

    if (o->p == NULL)
        luaL_error(L, "avashear.Profile: the profile is closed");
    return o->p;
}

#define L_D(name) {#name, offsetof(ava_profile, name), 'd'}
#define L_Z(name) {#name, offsetof(ava_profile, name), 'z'}
static const struct {
    const char *name;
    size_t offset;
    char kind;                /* 'd' double, 'z' size_t, 'b' branch */
} l_scalars[] = {
    L_D(mean_velocity), L_D(surface_velocity), L_D(mean_rke),
    L_D(basal_shear_rate), L_D(plug_thickness), L_D(dissipation),
    L_D(dissipation_viscous), L_D(dissipation_yield),
    L_D(dissipation_random), L_D(gravity_work), L_D(basal_work),
    L_D(surface_factor), L_D(shear_factor), L_D(momentum_factor),
    L_D(overthin_thickness), L_D(overthin_from), L_D(overthin_to),
    L_D(rke_top_outflow), {"branch", offsetof(ava_profile, branch), 'b'},
    L_Z(evaluations), L_Z(panels), L_Z(unresolved), L_Z(points),
};

#define L_A(name) {#name, offsetof(ava_profile, name)}
static const struct {
    const char *name;
    size_t offset;
} l_arrays[] = {
    L_A(z), L_A(u), L_A(shear_rate), L_A(rke), L_A(stress),
    L_A(normal_stress), L_A(mprime),
};

static const char *const l_states[] = {"rigid", "sheared", "overthin"};

/* Pushes scalar or array `k` of p (arrays as new 1-based tables); 0 if
 * there is no such field. */
static int l_profile_field(lua_State *L, const ava_profile *p, const char *k)
{
    const char *base = (const char *)p;
    size_t i, j;

    for (i = 0; i < sizeof l_scalars / sizeof l_scalars[0]; i++) {
        if (strcmp(k, l_scalars[i].name) != 0)
            continue;
        switch (l_scalars[i].kind) {
        case 'd':
            lua_pushnumber(L, *(const double *)(base + l_scalars[i].offset));
            break;
        case 'z':
            lua_pushinteger(L, (lua_Integer)
                            *(const size_t *)(base + l_scalars[i].offset));
            break;
        default:                        /* 1-based, as p.branches */
            lua_pushinteger(L, (lua_Integer)p->branch + 1);
        }
        return 1;
    }
    for (i = 0; i < sizeof l_arrays / sizeof l_arrays[0]; i++) {
        const double *x;

        if (strcmp(k, l_arrays[i].name) != 0)
            continue;
        x = *(double *const *)(base + l_arrays[i].offset);
        lua_createtable(L, p->points < INT_MAX ? (int)p->points : 0, 0);
        for (j = 0; j < p->points; j++) {
            lua_pushnumber(L, (lua_Number)x[j]);
            lua_rawseti(L, -2, (lua_Integer)j + 1);
        }
        return 1;
    }
    if (strcmp(k, "state") == 0) {
        lua_createtable(L, p->points < INT_MAX ? (int)p->points : 0, 0);
        for (j = 0; j < p->points; j++) {
            lua_pushstring(L, p->state[j] < 3 ? l_states[p->state[j]] : "?");
            lua_rawseti(L, -2, (lua_Integer)j + 1);
        }
        return 1;
    }
    return 0;
}

/* Methods, then the cache (inputs, branches, arrays built before), then
 * the scalars and arrays of the C struct; arrays are cached when built. */
static int l_profile_index(lua_State *L)
{
    const ava_profile *p;

    lua_pushvalue(L, 2);
    if (lua_rawget(L, lua_upvalueindex(1)) != LUA_TNIL)
        return 1;
    p = l_checkprofile(L, 1);
    lua_getiuservalue(L, 1, 1);
    lua_pushvalue(L, 2);
    if (lua_rawget(L, -2) != LUA_TNIL || lua_type(L, 2) != LUA_TSTRING)
        return 1;
    lua_pop(L, 1);
    if (!l_profile_field(L, p, lua_tostring(L, 2)))
        return 0;
    if (lua_type(L, -1) == LUA_TTABLE) {
        lua_pushvalue(L, 2);
        lua_pushvalue(L, -2);
        lua_rawset(L, -4);
    }
    return 1;
}

/* p:at(z): velocity [m/s] at height z [m] by Hermite interpolation. */
static int l_profile_at(lua_State *L)
{
    const ava_profile *p = l_checkprofile(L, 1);
    double z = (double)luaL_checknumber(L, 2), u;
    ava_error err;

    if (ava_profile_at(p, z, &u, &err) != AVA_OK)
        return l_failure(L, "Profile:at", "profile at", &err, NULL);
    lua_pushnumber(L, (lua_Number)u);
    return 1;
}

static int l_profile_gc(lua_State *L)
{
    l_profile *o = luaL_checkudata(L, 1, L_PROFILE);

    ava_profile_free(o->p);
    o->p = NULL;
    return 0;
}

static int l_profile_tostring(lua_State *L)
{
    const l_profile *o = luaL_checkudata(L, 1, L_PROFILE);
    const ava_profile *p = o->p;

    if (p == NULL) {
        lua_pushliteral(L, "profile (closed)");
        return 1;
    }
    lua_pushfstring(L,
        "profile (branch %d, %I points): mean velocity U_m = %f m/s, "
        "surface velocity u(h) = %f m/s, mean random kinetic energy "
        "R_m = %f J/m^3, basal shear rate = %f 1/s, plug thickness = %f m",
        p->branch + 1, (lua_Integer)p->points, (lua_Number)p->mean_velocity,
        (lua_Number)p->surface_velocity, (lua_Number)p->mean_rke,
        (lua_Number)p->basal_shear_rate, (lua_Number)p->plug_thickness);
    return 1;
}

/* ====================================================================== */
/* solvers                                                                */
/* ====================================================================== */

/* ava.solve{slope =, rheology =, rke =, slip =, points =, policy =,
 * tolerance =}: the profile of branch 1; p.branches lists every branch. */
int l_solve(lua_State *L)
{
    l_problem lp;
    ava_error err;
    int count, i, branches;

    l_checkopts(L, 1, "solve");
    l_problem_read(L, 1, &lp);
    if (ava_branch_count(&lp.pb, &count, &err) != AVA_OK)
        return l_problem_fail(L, &lp, "ava.solve", &err);
    if (count < 1) {
        ava_error_set(&err, AVA_ENOSTEADY, "%s", ava_strerror(AVA_ENOSTEADY));
        return l_problem_fail(L, &lp, "ava.solve", &err);
    }
    lua_createtable(L, count, 0);
    branches = lua_gettop(L);
    for (i = 0; i < count; i++) {
        l_profile *o = l_profile_push(L, lp.pb.points, lp.inputs, branches,
                                      "ava.solve");

        if (ava_solve_branch(&lp.pb, i, o->p, &err) != AVA_OK)
            return l_problem_fail(L, &lp, "ava.solve", &err);
        lua_rawseti(L, branches, i + 1);
    }
    lua_rawgeti(L, branches, 1);
    return 1;
}

/* ava.calibrate_angle{..., mean_velocity =, angle_tolerance =}: the angle
 * [deg] and its profile, whose problem.slope has that angle. */
int l_calibrate_angle(lua_State *L)
{
    l_problem lp;
    ava_error err;
    double mean = NAN, tol = 0, angle;
    ava_slope s;
    l_profile *o;
    int branches;

    l_checkopts(L, 1, "calibrate_angle");
    l_problem_read(L, 1, &lp);
    l_optnumber(L, 1, "mean_velocity", &mean);
    l_optnumber(L, 1, "angle_tolerance", &tol);
    if (ava_problem_check(&lp.pb, &err) != AVA_OK)
        return l_problem_fail(L, &lp, "ava.calibrate_angle", &err);
    lua_createtable(L, 1, 0);
    branches = lua_gettop(L);
    o = l_profile_push(L, lp.pb.points, lp.inputs, branches,
                       "ava.calibrate_angle");
    if (ava_calibrate_angle(&lp.pb, mean, tol, &angle, o->p, &err) != AVA_OK)
        return l_problem_fail(L, &lp, "ava.calibrate_angle", &err);
    lua_pushvalue(L, -1);
    lua_rawseti(L, branches, 1);
    s = lp.pb.slope;
    s.angle = angle;
    l_slope_push(L, &s);
    lua_setfield(L, lp.inputs, "slope");
    lua_pushnumber(L, (lua_Number)angle);
    lua_insert(L, -2);
    return 2;
}

void l_profile_open(lua_State *L)
{
    static const luaL_Reg meta[] = {
        {"__gc", l_profile_gc},
        {"__close", l_profile_gc},
        {"__tostring", l_profile_tostring},
        {NULL, NULL}
    };
    static const luaL_Reg methods[] = {
        {"at", l_profile_at},
        {NULL, NULL}
    };

    l_newclass(L, L_PROFILE, meta, methods, l_profile_index);
}
