/* interrupt_test.c: the host hooks of the binding: the opener linked into a
 * program and the interrupt flag (set: ava.solve raises "interrupted"). */
#include <stdio.h>

#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>

#include "avashear_lua.h"

static const char *const chunk =
    "local ava = require 'avashear'\n"
    "local s = ava.slope{ angle = 18, height = 2.4 }\n"
    "local r = ava.newtonian{ viscosity = 200 }\n"
    "local flag = ...\n"
    "local ok, err = pcall(ava.solve, { slope = s, rheology = r })\n"
    "if flag == 'set' then\n"
    "  assert(not ok and err == 'interrupted', tostring(err))\n"
    "  local ok2, err2 = pcall(ava.calibrate_angle, { slope = s, rheology = r,\n"
    "                                                 mean_velocity = 5 })\n"
    "  assert(not ok2 and err2 == 'interrupted', tostring(err2))\n"
    "else\n"
    "  assert(ok and math.abs(err.mean_velocity - 350 * 9.81 *\n"
    "         math.sin(math.rad(18)) * 2.4^2 / 600) < 1e-9, tostring(err))\n"
    "end\n";

static int run(lua_State *L, const char *flag)
{
    if (luaL_loadstring(L, chunk) != LUA_OK) {
        fprintf(stderr, "%s\n", lua_tostring(L, -1));
        return 1;
    }
    lua_pushstring(L, flag);
    if (lua_pcall(L, 1, 0, 0) != LUA_OK) {
        fprintf(stderr, "with the flag %s: %s\n", flag, lua_tostring(L, -1));
        lua_pop(L, 1);
        return 1;
    }
    printf("ok     flag %s\n", flag);
    return 0;
}

int main(void)
{
    volatile int flag = 0;
    int failed = 0;
    lua_State *L = luaL_newstate();

    if (L == NULL)
        return 1;
    luaL_openlibs(L);
    /* as the host does: the linked opener, then avashear/init.lua */
    luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_PRELOAD_TABLE);
    lua_pushcfunction(L, luaopen_avashear_core);
    lua_setfield(L, -2, "avashear.core");
    lua_pop(L, 1);

    avashear_lua_set_interrupt(L, &flag);
    failed += run(L, "clear");
    flag = 1;
    failed += run(L, "set");
    avashear_lua_set_interrupt(L, NULL);     /* removed: the flag is ignored */
    failed += run(L, "removed");
    lua_close(L);
    printf("%s\n", failed ? "FAILED" : "all passed");
    return failed != 0;
}
