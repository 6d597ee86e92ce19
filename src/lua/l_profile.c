/* avashear: ava.solve, ava.calibrate_angle and the Lua type avashear.Profile. */
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "l_util.h"

static const char *const l_policies[] = {"clip", "allow", "error", NULL};

/* ====================================================================== */
/* problems                                                               */
/* ====================================================================== */

/* l_problem (l_util.h): a problem read from an option table. */

static const l_field l_problem_fields[] = {
    {"slope", offsetof(l_problem, obj[0]), 'u', L_SLOPE, 0},
    {"rheology", offsetof(l_problem, obj[1]), 'u', L_RHEOLOGY, 0},
    {"rke", offsetof(l_problem, obj[2]), 'u', L_RKE, 0},
    {"slip", offsetof(l_problem, pb.slip), 'd', NULL, 0},
    {"points", offsetof(l_problem, pb.points), 'z', NULL, 0},
    {"tolerance", offsetof(l_problem, pb.tolerance), 'd', NULL, 0},
};

int l_solve_vary(const l_field **list)
{
    *list = l_problem_fields + 3;
    return 3;
}

void l_problem_read(lua_State *L, int t, const char *name, l_problem *lp)
{
    const l_field *fields = l_problem_fields;
    int top, k;
    unsigned given;

    t = lua_absindex(L, t);
    if (lua_gettop(L) < t)              /* f() means f{}: a slot for it */
        lua_settop(L, t);
    top = lua_gettop(L);
    lp->pb = ava_problem_defaults();
    lp->guard = 0;
    lp->errslot[0] = lp->errslot[1] = 0;
    lua_settop(L, top + 3);             /* the objects' slots */
    for (k = 0; k < 3; k++)
        lp->obj[k] = top + 1 + k;
    /* Objects given are of their type (l_readopts checks them); slope and
     * rheology are required, which the option checker ensures. */
    given = l_readopts(L, t, name, fields, 6, lp);
    if ((given & 3) != 3)
        luaL_error(L, "avashear: %s needs a slope and a rheology", name);
    lp->pb.slope = ((const l_slope *)lua_touserdata(L, lp->obj[0]))->s;
    lp->pb.rheology = ((const l_rheology *)lua_touserdata(L, lp->obj[1]))->r;
    if (given & 4)
        lp->pb.rke = ((const l_rke *)lua_touserdata(L, lp->obj[2]))->rke;
    else
        lp->obj[2] = 0;
    if (lua_getfield(L, t, "policy") == LUA_TSTRING)
        lp->pb.policy = luaL_checkoption(L, -1, NULL, l_policies);
    lua_pop(L, 1);
    lp->pb.interrupt = l_interrupt(L);
}

void l_problem_bind(lua_State *L, l_problem *lp)
{
    l_rheology *r = lua_touserdata(L, lp->obj[1]);
    l_rke *R = lp->obj[2] ? lua_touserdata(L, lp->obj[2]) : NULL;
    int n = 0;

    if (r->r.type == &ava_custom_type) {
        if (lp->guard == 0)
            lp->guard = l_guard_push(L);
        l_callback_bind(L, lp->guard, lp->obj[1], "stress", &r->cb);
        lp->errslot[n++] = r->cb.err;
    }
    if (R != NULL && R->rke.type == &ava_rke_callback_type) {
        if (lp->guard == 0)
            lp->guard = l_guard_push(L);
        l_callback_bind(L, lp->guard, lp->obj[2], "fn", &R->cb);
        lp->errslot[n++] = R->cb.err;
    }
}

const char *l_problem_callback(const ava_problem *pb)
{
    if (pb->rheology.type == &ava_custom_type)
        return "rheology";
    if (pb->rke.type == &ava_rke_callback_type)
        return "rke";
    return NULL;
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

/* A profile is one userdata: this struct, then its arrays.  The user
 * values are the cache (arrays built, p.problem, p.branches; created on
 * first use) and the objects of its problem. */
enum { L_UV_CACHE = 1, L_UV_SLOPE, L_UV_RHEOLOGY, L_UV_RKE, L_NUV = L_UV_RKE };

typedef struct l_profile {
    ava_profile *p;           /* &prof; NULL once closed */
    double slip, tolerance;   /* p.problem's numbers (the objects are user values) */
    size_t points;
    int policy;
    ava_profile prof;
    double data[];            /* the arrays: l_profile_bytes(prof.capacity) */
} l_profile;

/* Every array is a double but `state` (one byte a point). */
#define L_ARRAY_BYTES (7 * sizeof(double) + 1)

size_t l_profile_bytes(size_t capacity)
{
    return capacity * L_ARRAY_BYTES;
}

/* What ava_profile_alloc makes in nine allocations, in the caller's memory
 * (aligned for doubles, l_profile_bytes(capacity) long). */
void l_profile_place(ava_profile *p, void *mem, size_t capacity)
{
    double *x = mem;

    memset(p, 0, sizeof *p);
    p->capacity = capacity;
    p->z = x;
    p->u = x + capacity;
    p->shear_rate = x + 2 * capacity;
    p->rke = x + 3 * capacity;
    p->stress = x + 4 * capacity;
    p->normal_stress = x + 5 * capacity;
    p->mprime = x + 6 * capacity;
    p->state = (unsigned char *)(x + 7 * capacity);
}

static int l_profile_alloc(lua_State *L)
{
    lua_newuserdatauv(L, (size_t)lua_tointeger(L, 1), L_NUV);
    return 1;
}

ava_profile *l_profile_new(lua_State *L, const ava_problem *pb, int slope,
                           int rheology, int rke, const char *fname)
{
    size_t capacity = pb->points < 2 ? 2 : pb->points;
    int idx, k, slots[3];
    l_profile *o;
    ava_error err;

    slots[0] = slope ? lua_absindex(L, slope) : 0;
    slots[1] = rheology ? lua_absindex(L, rheology) : 0;
    slots[2] = rke ? lua_absindex(L, rke) : 0;
    /* A bad problem is reported as such, not as a lack of memory. */
    if (capacity > 100000 && ava_problem_check(pb, &err) != AVA_OK)
        l_failure(L, fname, fname + 4, &err, NULL);
    if (capacity > ((size_t)LUA_MAXINTEGER - sizeof *o) / L_ARRAY_BYTES)
        luaL_error(L, "%s: not enough memory for %I points", fname,
                   (lua_Integer)pb->points);
    /* A large profile that does not fit says so; a small one fails, if
     * ever, as any small allocation does (and skips the protected call). */
    if (capacity <= 20000)
        lua_newuserdatauv(L, sizeof *o + l_profile_bytes(capacity), L_NUV);
    else {
        lua_pushcfunction(L, l_profile_alloc);
        lua_pushinteger(L, (lua_Integer)(sizeof *o + l_profile_bytes(capacity)));
        if ((k = lua_pcall(L, 1, 1, 0)) != LUA_OK) {
            if (k == LUA_ERRMEM)
                luaL_error(L, "%s: not enough memory for %I points", fname,
                           (lua_Integer)pb->points);
            lua_error(L);
        }
    }
    idx = lua_gettop(L);
    o = lua_touserdata(L, idx);
    l_profile_place(&o->prof, o->data, capacity);
    o->p = &o->prof;
    o->slip = pb->slip;
    o->tolerance = pb->tolerance;
    o->points = pb->points;
    o->policy = pb->policy;
    l_setmetatable(L, L_PROFILE);
    for (k = 0; k < 3; k++)
        if (slots[k]) {
            lua_pushvalue(L, slots[k]);
            lua_setiuservalue(L, idx, L_UV_SLOPE + k);
        }
    return o->p;
}

/* Pushes the cache of the profile at idx, creating it on first use. */
static void l_profile_cache(lua_State *L, int idx)
{
    if (lua_getiuservalue(L, idx, L_UV_CACHE) == LUA_TNIL) {
        lua_pop(L, 1);
        lua_createtable(L, 0, 4);
        lua_pushvalue(L, -1);
        lua_setiuservalue(L, idx, L_UV_CACHE);
    }
}

void l_profile_set_branches(lua_State *L, int idx, int branches)
{
    idx = lua_absindex(L, idx);
    branches = lua_absindex(L, branches);
    l_profile_cache(L, idx);
    lua_pushvalue(L, branches);
    lua_setfield(L, -2, "branches");
    lua_pop(L, 1);
}

static l_profile *l_checkopen(lua_State *L, int idx)
{
    l_profile *o = l_checkudata(L, idx, L_PROFILE);

    if (o->p == NULL)
        luaL_error(L, "avashear.Profile: the profile is closed");
    return o;
}

/* The results by name.  Lookups go through a table from name to code
 * (interned strings, one hash lookup: no scan of the names). */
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
#define L_NSCALARS ((int)(sizeof l_scalars / sizeof l_scalars[0]))

#define L_A(name) {#name, offsetof(ava_profile, name)}
static const struct {
    const char *name;
    size_t offset;
} l_arrays[] = {
    L_A(z), L_A(u), L_A(shear_rate), L_A(rke), L_A(stress),
    L_A(normal_stress), L_A(mprime),
};
#define L_NARRAYS ((int)(sizeof l_arrays / sizeof l_arrays[0]))

/* Codes: 1..L_NSCALARS the scalars, then the arrays, state, problem and
 * branches. */
enum {
    L_CODE_ARRAY = L_NSCALARS + 1,
    L_CODE_STATE = L_CODE_ARRAY + L_NARRAYS,
    L_CODE_PROBLEM,
    L_CODE_BRANCHES
};

#define L_FIELDS "avashear.ProfileFields"

static void l_profile_fieldtable(lua_State *L)
{
    int i;

    lua_createtable(L, 0, L_CODE_BRANCHES);
    for (i = 0; i < L_NSCALARS; i++) {
        lua_pushinteger(L, i + 1);
        lua_setfield(L, -2, l_scalars[i].name);
    }
    for (i = 0; i < L_NARRAYS; i++) {
        lua_pushinteger(L, L_CODE_ARRAY + i);
        lua_setfield(L, -2, l_arrays[i].name);
    }
    lua_pushinteger(L, L_CODE_STATE);
    lua_setfield(L, -2, "state");
    lua_pushinteger(L, L_CODE_PROBLEM);
    lua_setfield(L, -2, "problem");
    lua_pushinteger(L, L_CODE_BRANCHES);
    lua_setfield(L, -2, "branches");
}

static void l_push_scalar(lua_State *L, const ava_profile *p, int code)
{
    const char *base = (const char *)p;
    size_t offset = l_scalars[code - 1].offset;

    switch (l_scalars[code - 1].kind) {
    case 'd':
        lua_pushnumber(L, (lua_Number)*(const double *)(base + offset));
        break;
    case 'z':
        lua_pushinteger(L, (lua_Integer)*(const size_t *)(base + offset));
        break;
    default:                            /* 1-based, as p.branches */
        lua_pushinteger(L, (lua_Integer)p->branch + 1);
    }
}

static const char *const l_states[] = {"rigid", "sheared", "overthin"};

/* Pushes the table for code (an array, state, problem or branches). */
static void l_profile_build(lua_State *L, int idx, const l_profile *o,
                            int code)
{
    const ava_profile *p = o->p;
    size_t j, n = p->points;

    if (code == L_CODE_PROBLEM) {       /* the options that reproduce it */
        lua_createtable(L, 0, 7);
        lua_getiuservalue(L, idx, L_UV_SLOPE);
        lua_setfield(L, -2, "slope");
        lua_getiuservalue(L, idx, L_UV_RHEOLOGY);
        lua_setfield(L, -2, "rheology");
        lua_getiuservalue(L, idx, L_UV_RKE);
        lua_setfield(L, -2, "rke");
        lua_pushnumber(L, (lua_Number)o->slip);
        lua_setfield(L, -2, "slip");
        lua_pushinteger(L, (lua_Integer)o->points);
        lua_setfield(L, -2, "points");
        lua_pushstring(L, o->policy >= 0 && o->policy <= 2
                          ? l_policies[o->policy] : "clip");
        lua_setfield(L, -2, "policy");
        lua_pushnumber(L, (lua_Number)o->tolerance);
        lua_setfield(L, -2, "tolerance");
        return;
    }
    if (code == L_CODE_BRANCHES) {      /* a single branch: itself */
        lua_createtable(L, 1, 0);
        lua_pushvalue(L, idx);
        lua_rawseti(L, -2, 1);
        return;
    }
    lua_createtable(L, n < INT_MAX ? (int)n : 0, 0);
    if (code == L_CODE_STATE) {
        for (j = 0; j < n; j++) {
            lua_pushstring(L, p->state[j] < 3 ? l_states[p->state[j]] : "?");
            lua_rawseti(L, -2, (lua_Integer)j + 1);
        }
        return;
    }
    {
        const double *x = *(double *const *)((const char *)p
                              + l_arrays[code - L_CODE_ARRAY].offset);

        for (j = 0; j < n; j++) {
            lua_pushnumber(L, (lua_Number)x[j]);
            lua_rawseti(L, -2, (lua_Integer)j + 1);
        }
    }
}

/* Methods, then the results by code: scalars straight from the struct,
 * tables from the cache or built and cached.  Upvalues: the methods, the
 * table of codes and the metatable. */
static int l_profile_index(lua_State *L)
{
    const l_profile *o = lua_touserdata(L, 1);
    int code;

    lua_pushvalue(L, 2);
    if (lua_rawget(L, lua_upvalueindex(1)) != LUA_TNIL)
        return 1;
    /* a profile: its metatable is the third upvalue */
    if (o == NULL || !lua_getmetatable(L, 1)
        || !lua_rawequal(L, -1, lua_upvalueindex(3)))
        luaL_typeerror(L, 1, L_PROFILE);
    if (o->p == NULL)
        luaL_error(L, "avashear.Profile: the profile is closed");
    lua_pushvalue(L, 2);
    if (lua_rawget(L, lua_upvalueindex(2)) != LUA_TNUMBER)
        return 0;
    code = (int)lua_tointeger(L, -1);
    if (code <= L_NSCALARS) {
        l_push_scalar(L, o->p, code);
        return 1;
    }
    l_profile_cache(L, 1);
    lua_pushvalue(L, 2);
    if (lua_rawget(L, -2) != LUA_TNIL)
        return 1;
    lua_pop(L, 1);
    l_profile_build(L, 1, o, code);
    lua_pushvalue(L, 2);
    lua_pushvalue(L, -2);
    lua_rawset(L, -4);
    return 1;
}

int l_profile_codes(lua_State *L, int keys, int *codes, int max)
{
    int i, n;

    keys = lua_absindex(L, keys);
    n = (int)lua_rawlen(L, keys);
    if (n > max)
        n = max;
    lua_getfield(L, LUA_REGISTRYINDEX, L_FIELDS);
    for (i = 0; i < n; i++) {
        lua_rawgeti(L, keys, i + 1);
        lua_rawget(L, -2);
        codes[i] = (int)lua_tointeger(L, -1);
        if (codes[i] < 1 || codes[i] > L_NSCALARS)
            codes[i] = 0;
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
    return n;
}

void l_profile_copy(lua_State *L, const ava_profile *p, int row, int keys,
                    const int *codes, int n)
{
    int i;

    row = lua_absindex(L, row);
    keys = lua_absindex(L, keys);
    for (i = 0; i < n; i++)
        if (codes[i]) {
            lua_rawgeti(L, keys, i + 1);
            l_push_scalar(L, p, codes[i]);
            lua_rawset(L, row);
        }
}

void l_row_new(lua_State *L, int point, int extra)
{
    int n = 0;

    point = lua_absindex(L, point);
    lua_pushnil(L);
    while (lua_next(L, point)) {
        lua_pop(L, 1);
        n++;
    }
    lua_createtable(L, 0, n + extra);
    lua_pushnil(L);
    while (lua_next(L, point)) {
        lua_pushvalue(L, -2);
        lua_insert(L, -2);
        lua_rawset(L, -4);
    }
}

/* core._profile_codes(keys): the codes of the result names in the list
 * keys, packed in a string (one byte each, 0 for a name that is not a
 * scalar result), for core._profile_row. */
#define L_MAXKEYS 64
static int l_profile_codes_lua(lua_State *L)
{
    int codes[L_MAXKEYS], n, i;
    char packed[L_MAXKEYS];

    luaL_checktype(L, 1, LUA_TTABLE);
    n = l_profile_codes(L, 1, codes, L_MAXKEYS);
    for (i = 0; i < n; i++)
        packed[i] = (char)codes[i];
    lua_pushlstring(L, packed, (size_t)n);
    return 1;
}

/* core._profile_row(point, p, keys, codes): a new row holding the pairs of
 * the table point and p[k] for the scalar results named in the list keys
 * (codes: core._profile_codes(keys)), what ava.sweep makes of a profile,
 * sized for them at once; nil if p is not an open profile. */
static int l_profile_row(lua_State *L)
{
    const l_profile *o = l_testudata(L, 2, L_PROFILE);
    int codes[L_MAXKEYS], n, i;
    size_t len;
    const char *packed;

    luaL_checktype(L, 1, LUA_TTABLE);
    luaL_checktype(L, 3, LUA_TTABLE);
    packed = luaL_checklstring(L, 4, &len);
    if (o == NULL || o->p == NULL) {
        lua_pushnil(L);
        return 1;
    }
    n = len < L_MAXKEYS ? (int)len : L_MAXKEYS;
    for (i = 0; i < n; i++) {
        codes[i] = (unsigned char)packed[i];
        if (codes[i] > L_NSCALARS)
            codes[i] = 0;
    }
    l_row_new(L, 1, n + 1);
    l_profile_copy(L, o->p, -1, 3, codes, n);
    return 1;
}

/* p:at(z): velocity [m/s] at height z [m] by Hermite interpolation. */
static int l_profile_at(lua_State *L)
{
    const ava_profile *p = l_checkopen(L, 1)->p;
    double z = (double)luaL_checknumber(L, 2), u;
    ava_error err;

    if (ava_profile_at(p, z, &u, &err) != AVA_OK)
        return l_failure(L, "Profile:at", "profile at", &err, NULL);
    lua_pushnumber(L, (lua_Number)u);
    return 1;
}

/* The memory is the userdata's: closing only marks it. */
static int l_profile_close(lua_State *L)
{
    l_profile *o = l_checkudata(L, 1, L_PROFILE);

    o->p = NULL;
    return 0;
}

static int l_profile_tostring(lua_State *L)
{
    const l_profile *o = l_checkudata(L, 1, L_PROFILE);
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

int l_profile_branches(lua_State *L, int first, const ava_problem *pb,
                       const int obj[3], int count, ava_error *err)
{
    int i, branches;

    if (count < 2)
        return AVA_OK;
    first = first ? lua_absindex(L, first) : 0;
    lua_createtable(L, count, 0);
    branches = lua_gettop(L);
    if (first) {
        lua_pushvalue(L, first);
        lua_rawseti(L, branches, 1);
    }
    for (i = 1; i < count; i++) {
        ava_profile *p = l_profile_new(L, pb, obj[0], obj[1], obj[2],
                                       "ava.solve");
        int st = ava_solve_branch(pb, i, p, err);

        if (st != AVA_OK) {
            lua_settop(L, branches - 1);
            return st;
        }
        lua_rawseti(L, branches, i + 1);
    }
    for (i = first ? 1 : 2; i <= count; i++) {
        lua_rawgeti(L, branches, i);
        l_profile_set_branches(L, -1, branches);
        lua_pop(L, 1);
    }
    lua_settop(L, branches - 1);
    return AVA_OK;
}

/* ava.solve{slope =, rheology =, rke =, slip =, points =, policy =,
 * tolerance =}: the profile of branch 1; p.branches lists every branch
 * (only a self-consistent R has more than one, and asks how many first). */
int l_solve(lua_State *L)
{
    l_problem lp;
    ava_error err;
    ava_profile *p;
    int count = 1, first;

    l_problem_read(L, 1, "solve", &lp);
    l_problem_bind(L, &lp);
    if (lp.pb.rke.type != NULL && lp.pb.rke.type->branches != NULL) {
        if (ava_branch_count(&lp.pb, &count, &err) != AVA_OK)
            return l_problem_fail(L, &lp, "ava.solve", &err);
        if (count < 1) {
            ava_error_set(&err, AVA_ENOSTEADY, "%s", ava_strerror(AVA_ENOSTEADY));
            return l_problem_fail(L, &lp, "ava.solve", &err);
        }
    }
    p = l_profile_new(L, &lp.pb, lp.obj[0], lp.obj[1], lp.obj[2], "ava.solve");
    first = lua_gettop(L);
    if (ava_solve_branch(&lp.pb, 0, p, &err) != AVA_OK
        || l_profile_branches(L, first, &lp.pb, lp.obj, count, &err) != AVA_OK)
        return l_problem_fail(L, &lp, "ava.solve", &err);
    lua_settop(L, first);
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
    ava_profile *p;
    int prof;

    l_problem_read(L, 1, "calibrate_angle", &lp);
    l_problem_bind(L, &lp);
    l_optnumber(L, 1, "mean_velocity", &mean);
    l_optnumber(L, 1, "angle_tolerance", &tol);
    if (ava_problem_check(&lp.pb, &err) != AVA_OK)
        return l_problem_fail(L, &lp, "ava.calibrate_angle", &err);
    p = l_profile_new(L, &lp.pb, lp.obj[0], lp.obj[1], lp.obj[2],
                      "ava.calibrate_angle");
    prof = lua_gettop(L);
    if (ava_calibrate_angle(&lp.pb, mean, tol, &angle, p, &err) != AVA_OK)
        return l_problem_fail(L, &lp, "ava.calibrate_angle", &err);
    s = lp.pb.slope;
    s.angle = angle;
    l_slope_push(L, &s);
    lua_setiuservalue(L, prof, L_UV_SLOPE);
    lua_pushnumber(L, (lua_Number)angle);
    lua_pushvalue(L, prof);
    return 2;
}

const luaL_Reg l_profile_funcs[] = {
    {"_profile_row", l_profile_row},
    {"_profile_codes", l_profile_codes_lua},
    {NULL, NULL}
};

void l_profile_open(lua_State *L)
{
    static const luaL_Reg meta[] = {
        {"__close", l_profile_close},
        {"__tostring", l_profile_tostring},
        {NULL, NULL}
    };
    static const luaL_Reg methods[] = {
        {"at", l_profile_at},
        {NULL, NULL}
    };

    l_newmetatable(L, L_PROFILE);
    luaL_setfuncs(L, meta, 0);
    lua_newtable(L);
    luaL_setfuncs(L, methods, 0);
    lua_pushvalue(L, -1);
    l_profile_fieldtable(L);
    lua_pushvalue(L, -1);
    lua_setfield(L, LUA_REGISTRYINDEX, L_FIELDS);
    lua_pushvalue(L, -4);
    lua_pushcclosure(L, l_profile_index, 3);
    lua_setfield(L, -3, "__index");
    lua_remove(L, -2);                  /* leave only the methods table */
}
