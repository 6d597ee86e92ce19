# Lua specs, run by a stock lua5.4 against the build tree, and a C test of
# the binding's host hooks.
find_program(AVA_LUA_EXECUTABLE NAMES lua5.4 REQUIRED)

# Semicolons inside a value are escaped so that ENVIRONMENT keeps them.
set(ava_lua_env
  "LUA_PATH=${PROJECT_SOURCE_DIR}/lua/?.lua\\;${PROJECT_SOURCE_DIR}/lua/?/init.lua\\;\\;"
  "LUA_CPATH=${CMAKE_BINARY_DIR}/?.so\\;\\;"
  "AVASHEAR_VERSION=${PROJECT_VERSION}")

function(ava_lua_spec name)
  add_test(NAME lua_${name}
           COMMAND ${AVA_LUA_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/spec.lua
                   ${CMAKE_CURRENT_SOURCE_DIR}/${name}_spec.lua)
  set_tests_properties(lua_${name} PROPERTIES ENVIRONMENT "${ava_lua_env}")
endfunction()

foreach(spec module rheology rke solve calibrate errors callback fit)
  ava_lua_spec(${spec})
endforeach()

# ava.column and ava.sweep: the specs also run the host program to
# interrupt a run by Ctrl-C.
foreach(spec column sweep sweep_base)
  ava_lua_spec(${spec})
  set_tests_properties(lua_${spec} PROPERTIES TIMEOUT 300)
  if(TARGET avashear_cli)
    set_property(TEST lua_${spec} APPEND PROPERTY ENVIRONMENT
                 "AVASHEAR_HOST=$<TARGET_FILE:avashear_cli>")
  endif()
endforeach()

add_executable(lua_interrupt_test interrupt_test.c)
target_link_libraries(lua_interrupt_test PRIVATE avashear_lua PkgConfig::LUA)
add_test(NAME lua_interrupt COMMAND lua_interrupt_test)
set_tests_properties(lua_interrupt PROPERTIES ENVIRONMENT "${ava_lua_env}")
