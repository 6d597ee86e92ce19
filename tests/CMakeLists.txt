add_subdirectory(c)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lua/CMakeLists.txt)
  add_subdirectory(lua)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/CMakeLists.txt)
  add_subdirectory(scenarios)
endif()

# docs/lua-api.md is generated from lua/avashear/options.lua: fail when it
# is stale (regenerate with the command in tools/gen_lua_api.lua).
find_program(AVA_LUA5_4 NAMES lua5.4 lua)
if(AVA_LUA5_4)
  add_test(NAME docs_lua_api_current
    COMMAND ${CMAKE_COMMAND}
      -DLUA=${AVA_LUA5_4} -DSRC=${PROJECT_SOURCE_DIR} -DBIN=${CMAKE_BINARY_DIR}
      -P ${PROJECT_SOURCE_DIR}/tools/check_lua_api.cmake)
  set_tests_properties(docs_lua_api_current PROPERTIES LABELS "docs")
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/valgrind/CMakeLists.txt)
  add_subdirectory(valgrind)
endif()
