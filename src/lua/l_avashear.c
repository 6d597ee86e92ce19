/* avashear: the opener of the C module avashear.core and the host's hooks. */
#include <string.h>

#include "avashear_lua.h"
#include "l_util.h"

/* ava.type(v): "slope", "rheology", "rke", "profile", "column" or nil. */
static int l_type(lua_State *L)
{
    static const char *const names[][2] = {
        {L_SLOPE, "slope"}, {L_RHEOLOGY, "rheology"}, {L_RKE, "rke"},
        {L_PROFILE, "profile"}, {L_COLUMN, "column"},
    };
    size_t i;

    for (i = 0; i < sizeof names / sizeof names[0]; i++)
        if (l_testudata(L, 1, names[i][0]) != NULL) {
            lua_pushstring(L, names[i][1]);
            return 1;
        }
    luaL_pushfail(L);
    return 1;
}

/* core.defaults(name): the engine's defaults for the options of public
 * function `name` (NaN, i.e. unset, left out), or nil. */
static int l_defaults(lua_State *L)
{
    const char *name = luaL_checkstring(L, 1);

    if (strcmp(name, "slope") == 0) {
        ava_slope s = ava_slope_defaults();
        l_slope_fields(L, &s);
        return 1;
    }
    if (strcmp(name, "solve") == 0 || strcmp(name, "calibrate_angle") == 0)
        return l_problem_defaults(L);
    if (strcmp(name, "fit") == 0)
        return l_fit_defaults(L);
    if (strcmp(name, "column") == 0)
        return l_column_defaults(L);
    if (strncmp(name, "rke.", 4) == 0 ? l_rke_defaults(L, name + 4)
                                      : l_rheology_defaults(L, name))
        return 1;
    luaL_pushfail(L);
    return 1;
}

void avashear_lua_set_interrupt(lua_State *L, volatile int *flag)
{
    if (flag != NULL)
        lua_pushlightuserdata(L, (void *)flag);
    else
        lua_pushnil(L);
    lua_rawsetp(L, LUA_REGISTRYINDEX, l_interrupt_key);
}

/* Every function has the module table as its upvalue: that is where the
 * option checker (_check) hangs, so the binding keeps no global state. */
int luaopen_avashear_core(lua_State *L)
{
    static const luaL_Reg funcs[] = {
        {"slope", l_slope_new},
        {"solve", l_solve},
        {"calibrate_angle", l_calibrate_angle},
        {"fit", l_fit},
        {"column", l_column},
        {"type", l_type},
        {"defaults", l_defaults},
        {NULL, NULL}
    };
    static const struct {
        const char *name;
        void (*open)(lua_State *L);
    } classes[] = {
        {"Slope", l_slope_open}, {"Rheology", l_rheology_open},
        {"Rke", l_rke_open}, {"Profile", l_profile_open},
        {"Column", l_column_open},
    };
    size_t i;

    luaL_checkversion(L);
    l_guard_open(L);
    l_sweep_open(L);
    lua_newtable(L);
    lua_pushvalue(L, -1);
    luaL_setfuncs(L, funcs, 1);
    lua_pushvalue(L, -1);
    luaL_setfuncs(L, l_rheology_funcs, 1);
    lua_pushvalue(L, -1);
    luaL_setfuncs(L, l_profile_funcs, 1);
    lua_pushvalue(L, -1);
    luaL_setfuncs(L, l_sweep_funcs, 1);
    lua_newtable(L);
    lua_pushvalue(L, -2);
    luaL_setfuncs(L, l_rke_funcs, 1);
    lua_setfield(L, -2, "rke");

    lua_newtable(L);                    /* methods tables, by type name */
    lua_newtable(L);                    /* and metatables, for avashear/init.lua */
    for (i = 0; i < sizeof classes / sizeof classes[0]; i++) {
        classes[i].open(L);
        lua_setfield(L, -3, classes[i].name);
        lua_pushfstring(L, "avashear.%s", classes[i].name);
        luaL_getmetatable(L, lua_tostring(L, -1));
        lua_setfield(L, -3, classes[i].name);
        lua_pop(L, 1);
    }
    lua_setfield(L, -3, "metatables");
    lua_setfield(L, -2, "methods");

    l_fit_parameters(L);
    lua_setfield(L, -2, "fit_parameters");

    lua_pushstring(L, ava_version());
    lua_setfield(L, -2, "version");
    return 1;
}
