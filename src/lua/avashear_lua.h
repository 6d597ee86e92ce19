/* avashear: the Lua 5.4 binding's entry points for a host program. */
#ifndef AVASHEAR_LUA_H
#define AVASHEAR_LUA_H

#include <lua.h>

/* Opens the C module "avashear.core" (what require finds in core.so). */
int luaopen_avashear_core(lua_State *L);

/* Hands the binding a flag that the host sets (from a SIGINT handler) to
 * stop a long computation: every engine call made through L polls it and a
 * non-zero value ends the call with the Lua error "interrupted".  The
 * binding never writes the flag; the host clears it.  NULL removes it. */
void avashear_lua_set_interrupt(lua_State *L, volatile int *flag);

#endif
