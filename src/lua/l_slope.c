/* avashear: the Lua type avashear.Slope (geometry and stresses of the flow). */
#include <stddef.h>

#include "l_util.h"

void l_slope_fields(lua_State *L, const ava_slope *s)
{
    lua_createtable(L, 0, 4);
    l_setnumber(L, "angle", s->angle);
    l_setnumber(L, "height", s->height);
    l_setnumber(L, "density", s->density);
    l_setnumber(L, "gravity", s->gravity);
}

static void l_slope_options(lua_State *L, const l_object *obj)
{
    l_slope_fields(L, &((const l_slope *)obj)->s);
}

/* The options table is built on first use (l_object_fields). */
void l_slope_push(lua_State *L, const ava_slope *s)
{
    l_slope *o = lua_newuserdatauv(L, sizeof *o, 1);

    o->kind = "slope";
    o->fields = l_slope_options;
    o->s = *s;
    l_setmetatable(L, L_SLOPE);
}

static const l_field l_slope_list[] = {
    {"angle", offsetof(ava_slope, angle), 'd', NULL, 0},
    {"height", offsetof(ava_slope, height), 'd', NULL, 0},
    {"density", offsetof(ava_slope, density), 'd', NULL, 0},
    {"gravity", offsetof(ava_slope, gravity), 'd', NULL, 0},
};

int l_slope_vary(const l_field **list)
{
    *list = l_slope_list;
    return 4;
}

/* ava.slope{angle =, height =, density =, gravity =} */
int l_slope_new(lua_State *L)
{
    ava_slope s = ava_slope_defaults();
    ava_error err;

    l_readopts(L, 1, "slope", l_slope_list, 4, &s);
    if (ava_slope_check(&s, &err) != AVA_OK)
        return l_failure(L, "ava.slope", "slope", &err, NULL);
    l_slope_push(L, &s);
    return 1;
}

static int l_slope_tostring(lua_State *L)
{
    const l_slope *o = l_checkudata(L, 1, L_SLOPE);

    lua_pushfstring(L,
        "slope: angle phi = %f deg, flow height h = %f m, density rho = %f "
        "kg/m^3, gravity g = %f m/s^2; shear stress S(z) = rho g sin(phi) "
        "(h - z) and normal stress N(z) = rho g cos(phi) (h - z) [Pa], "
        "z [m] from the bed",
        (lua_Number)o->s.angle, (lua_Number)o->s.height,
        (lua_Number)o->s.density, (lua_Number)o->s.gravity);
    return 1;
}

void l_slope_open(lua_State *L)
{
    static const luaL_Reg meta[] = {
        {"__tostring", l_slope_tostring},
        {NULL, NULL}
    };
    static const luaL_Reg methods[] = {
        {"options", l_object_options},
        {NULL, NULL}
    };

    l_newclass(L, L_SLOPE, meta, methods, l_object_index);
}
