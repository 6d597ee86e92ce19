/* avashear: the Lua type avashear.Rheology (constitutive laws and presets). */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "l_util.h"

/* q is given directly or through alpha and beta: giving one way unsets the
 * other (clears, for ava.sweep's base form; l_norem_new does it here). */
enum { L_GIVEN_Q = 1 << 5, L_GIVEN_ALPHA = 1 << 6, L_GIVEN_BETA = 1 << 7 };
#define L_NF(name, clears) \
    {#name, offsetof(ava_norem_params, name), 'd', NULL, clears}
static const l_field l_norem_options_list[] = {
    L_NF(cohesion, 0), L_NF(friction, 0), L_NF(friction_exponent, 0),
    L_NF(viscosity, 0), L_NF(exponent, 0),
    L_NF(production_decay, L_GIVEN_ALPHA | L_GIVEN_BETA),
    L_NF(alpha, L_GIVEN_Q), L_NF(beta, L_GIVEN_Q),
};

#define L_MF(name) {#name, offsetof(ava_mu_i_params, name), 'd', NULL, 0}
static const l_field l_mu_i_options_list[] = {
    L_MF(mu_s), L_MF(mu_2), L_MF(i0), L_MF(grain_diameter),
    L_MF(particle_density),
};

/* Pushes a table of the set (non-NaN) parameters, as ava.rheology takes them. */
static void l_norem_fields(lua_State *L, const ava_norem_params *p)
{
    lua_createtable(L, 0, 8);
    l_setnumber(L, "cohesion", p->cohesion);
    l_setnumber(L, "friction", p->friction);
    l_setnumber(L, "friction_exponent", p->friction_exponent);
    l_setnumber(L, "viscosity", p->viscosity);
    l_setnumber(L, "exponent", p->exponent);
    l_setnumber(L, "production_decay", p->production_decay);
    l_setnumber(L, "alpha", p->alpha);
    l_setnumber(L, "beta", p->beta);
}

static void l_mu_i_fields(lua_State *L, const ava_mu_i_params *p)
{
    lua_createtable(L, 0, 5);
    l_setnumber(L, "mu_s", p->mu_s);
    l_setnumber(L, "mu_2", p->mu_2);
    l_setnumber(L, "i0", p->i0);
    l_setnumber(L, "grain_diameter", p->grain_diameter);
    l_setnumber(L, "particle_density", p->particle_density);
}

static void l_norem_options(lua_State *L, const l_object *obj)
{
    l_norem_fields(L, &((const l_rheology *)obj)->u.norem);
}

static void l_mu_i_options(lua_State *L, const l_object *obj)
{
    l_mu_i_fields(L, &((const l_rheology *)obj)->u.mu_i);
}

/* A new rheology in the safe state: no type until it is filled in.  With
 * fields NULL its options table must be on top of the stack. */
static l_rheology *l_rheology_alloc(lua_State *L, const char *kind,
                                    l_fields_fn fields)
{
    l_rheology *o = lua_newuserdatauv(L, sizeof *o, 1);

    memset(o, 0, sizeof *o);
    o->kind = kind;
    o->fields = fields;
    l_setmetatable(L, L_RHEOLOGY);
    if (fields == NULL) {
        lua_insert(L, -2);
        lua_setiuservalue(L, -2, 1);
    }
    return o;
}

/* Validates the new rheology on top of the stack; leaves it. */
static int l_rheology_finish(lua_State *L, l_rheology *o, const char *fname)
{
    ava_error err;

    if (ava_rheology_check(&o->r, &err) != AVA_OK)
        return l_failure(L, fname, o->r.type == &ava_norem_type
                                   ? "rheology" : o->kind, &err, NULL);
    return 1;
}

/* ---- Norem family and its presets ------------------------------------- */

static const struct {
    const char *kind;
    ava_norem_params (*defaults)(void);
} l_presets[] = {
    {"rheology", ava_norem_defaults},
    {"newtonian", ava_newtonian_defaults},
    {"bingham", ava_bingham_defaults},
    {"coulomb_viscous", ava_coulomb_viscous_defaults},
    {"bagnold", ava_bagnold_defaults},
    {"buser_bartelt", ava_buser_bartelt_defaults},
};

/* The preset's defaults, overridden by the given options.  q is given
 * either directly or through alpha and beta: giving one way unsets the
 * other way's defaults, as the engine's parameter struct expects. */
static int l_norem_new(lua_State *L, int preset)
{
    const char *kind = l_presets[preset].kind;
    ava_norem_params p = l_presets[preset].defaults();
    l_rheology *o;
    char fname[32];
    unsigned given = l_readopts(L, 1, kind, l_norem_options_list, 8, &p);
    int q = (given & L_GIVEN_Q) != 0, a = (given & L_GIVEN_ALPHA) != 0,
        b = (given & L_GIVEN_BETA) != 0;

    if ((a || b) && !q)
        p.production_decay = NAN;
    if (q && !a && !b)
        p.alpha = p.beta = NAN;

    o = l_rheology_alloc(L, kind, l_norem_options);
    o->u.norem = p;
    o->r.type = &ava_norem_type;
    o->r.params = &o->u.norem;
    snprintf(fname, sizeof fname, "ava.%s", kind);
    return l_rheology_finish(L, o, fname);
}

static int l_rheology_norem(lua_State *L) { return l_norem_new(L, 0); }
static int l_rheology_newtonian(lua_State *L) { return l_norem_new(L, 1); }
static int l_rheology_bingham(lua_State *L) { return l_norem_new(L, 2); }
static int l_rheology_coulomb_viscous(lua_State *L) { return l_norem_new(L, 3); }
static int l_rheology_bagnold(lua_State *L) { return l_norem_new(L, 4); }
static int l_rheology_buser_bartelt(lua_State *L) { return l_norem_new(L, 5); }

/* ---- mu(I) ------------------------------------------------------------- */

static int l_rheology_mu_i(lua_State *L)
{
    ava_mu_i_params p = ava_mu_i_defaults();
    l_rheology *o;

    l_readopts(L, 1, "mu_i", l_mu_i_options_list, 5, &p);

    o = l_rheology_alloc(L, "mu_i", l_mu_i_options);
    o->u.mu_i = p;
    o->r.type = &ava_mu_i_type;
    o->r.params = &o->u.mu_i;
    return l_rheology_finish(L, o, "ava.mu_i");
}

int l_rheology_vary(const l_rheology *o, const l_field **list)
{
    if (o->r.type == &ava_norem_type) {
        *list = l_norem_options_list;
        return 8;
    }
    if (o->r.type == &ava_mu_i_type) {
        *list = l_mu_i_options_list;
        return 5;
    }
    *list = NULL;
    return 0;
}

/* ---- a law written in Lua ---------------------------------------------- */

static int l_custom_stress(void *ud, double gdot, double N, double R,
                           double *S)
{
    const double args[3] = {gdot, N, R};

    return l_callback_call(ud, 3, args, S);
}

/* ava.custom_rheology(function(shear_rate, normal_stress, rke) end) or
 * ava.custom_rheology{stress = f, label =, shear_rate_scale =} */
static int l_rheology_custom(lua_State *L)
{
    ava_custom_params p = ava_custom_defaults();
    l_rheology *o;
    int t;

    l_positional(L, 1, "stress");
    l_checkopts(L, 1, "custom_rheology");
    l_optnumber(L, 1, "shear_rate_scale", &p.shear_rate_scale);

    lua_createtable(L, 0, 3);
    t = lua_gettop(L);
    lua_getfield(L, 1, "stress");
    lua_setfield(L, t, "stress");
    if (lua_getfield(L, 1, "label") == LUA_TSTRING)
        p.label = lua_tostring(L, -1);  /* anchored in the options table */
    lua_setfield(L, t, "label");
    l_setnumber(L, "shear_rate_scale", p.shear_rate_scale);

    o = l_rheology_alloc(L, "custom_rheology", NULL);
    o->cb.what = "custom rheology stress(shear_rate, normal_stress, rke) [Pa]";
    p.stress = l_custom_stress;
    p.userdata = &o->cb;
    o->u.custom = p;
    o->r.type = &ava_custom_type;
    o->r.params = &o->u.custom;
    return l_rheology_finish(L, o, "ava.custom_rheology");
}

/* ---- methods ------------------------------------------------------------ */

static int describe(const void *r, char *buf, size_t size)
{
    return ava_rheology_describe(r, buf, size);
}

static int l_rheology_tostring(lua_State *L)
{
    const l_rheology *o = l_checkudata(L, 1, L_RHEOLOGY);

    return l_push_description(L, describe, &o->r);
}

const luaL_Reg l_rheology_funcs[] = {
    {"rheology", l_rheology_norem},
    {"newtonian", l_rheology_newtonian},
    {"bingham", l_rheology_bingham},
    {"coulomb_viscous", l_rheology_coulomb_viscous},
    {"bagnold", l_rheology_bagnold},
    {"buser_bartelt", l_rheology_buser_bartelt},
    {"mu_i", l_rheology_mu_i},
    {"custom_rheology", l_rheology_custom},
    {NULL, NULL}
};

/* The engine's defaults for constructor `kind` (for the help data). */
int l_rheology_defaults(lua_State *L, const char *kind)
{
    size_t i;

    for (i = 0; i < sizeof l_presets / sizeof l_presets[0]; i++)
        if (strcmp(kind, l_presets[i].kind) == 0) {
            ava_norem_params p = l_presets[i].defaults();
            l_norem_fields(L, &p);
            return 1;
        }
    if (strcmp(kind, "mu_i") == 0) {
        ava_mu_i_params p = ava_mu_i_defaults();
        l_mu_i_fields(L, &p);
        return 1;
    }
    if (strcmp(kind, "custom_rheology") == 0) {
        ava_custom_params p = ava_custom_defaults();
        lua_createtable(L, 0, 1);
        l_setnumber(L, "shear_rate_scale", p.shear_rate_scale);
        return 1;
    }
    return 0;
}

void l_rheology_open(lua_State *L)
{
    static const luaL_Reg meta[] = {
        {"__tostring", l_rheology_tostring},
        {NULL, NULL}
    };
    static const luaL_Reg methods[] = {
        {"options", l_object_options},
        {NULL, NULL}
    };

    l_newclass(L, L_RHEOLOGY, meta, methods, l_object_index);
}
