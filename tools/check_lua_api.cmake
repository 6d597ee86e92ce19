# Regenerates the Lua API reference and compares it with docs/lua-api.md.
set(ENV{LUA_PATH} "${SRC}/lua/?.lua;${SRC}/lua/?/init.lua;;")
set(ENV{LUA_CPATH} "${BIN}/?.so;;")
execute_process(COMMAND ${LUA} ${SRC}/tools/gen_lua_api.lua
                OUTPUT_VARIABLE generated RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "tools/gen_lua_api.lua failed (${rc})")
endif()
file(READ ${SRC}/docs/lua-api.md committed)
if(NOT generated STREQUAL committed)
  file(WRITE ${BIN}/lua-api.generated.md "${generated}")
  message(FATAL_ERROR "docs/lua-api.md is out of date with lua/avashear/options.lua: "
          "see ${BIN}/lua-api.generated.md, or regenerate it with tools/gen_lua_api.lua")
endif()
