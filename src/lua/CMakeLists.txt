# The Lua binding: one set of objects, archived for the host program and
# linked into the module avashear/core.so for a stock lua5.4.
add_library(avashear_lua_objects OBJECT
  l_avashear.c
  l_util.c
  l_slope.c
  l_rheology.c
  l_rke.c
  l_profile.c
  l_fit.c
  l_column.c
  l_sweep.c
)
# Only Lua's headers: the interpreter (lua5.4 or the host) provides its
# symbols at run time, so the module is not linked against liblua.
target_include_directories(avashear_lua_objects PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}
  $<TARGET_PROPERTY:PkgConfig::LUA,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(avashear_lua_objects PUBLIC avashear)
set_target_properties(avashear_lua_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON)

# For the host: link this plus liblua; it declares avashear_lua.h.
add_library(avashear_lua STATIC $<TARGET_OBJECTS:avashear_lua_objects>)
target_include_directories(avashear_lua PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(avashear_lua PUBLIC avashear)
set_target_properties(avashear_lua PROPERTIES POSITION_INDEPENDENT_CODE ON)

# require "avashear.core" finds ${CMAKE_BINARY_DIR}/avashear/core.so.
add_library(avashear_lua_module MODULE $<TARGET_OBJECTS:avashear_lua_objects>)
target_link_libraries(avashear_lua_module PRIVATE avashear)
set_target_properties(avashear_lua_module PROPERTIES
  PREFIX ""
  OUTPUT_NAME core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/avashear)
install(TARGETS avashear_lua_module
        LIBRARY DESTINATION ${AVA_LUA_CMOD_DIR}/avashear)
