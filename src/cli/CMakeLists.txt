# The host program: the engine and the binding linked into a Lua 5.4
# interpreter with a REPL.  The target is avashear_cli because the engine
# library already owns the name avashear; the file is still bin/avashear.
option(AVA_READLINE "Line editing, history and Tab completion in the REPL" ON)

add_executable(avashear_cli avashear.c repl.c sandbox.c)
set_target_properties(avashear_cli PROPERTIES
  OUTPUT_NAME avashear
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_include_directories(avashear_cli PRIVATE ${PROJECT_SOURCE_DIR}/src/lua)
target_link_libraries(avashear_cli PRIVATE avashear_lua avashear PkgConfig::LUA)

# The pure-Lua modules: the source tree, so a build runs uninstalled, then
# the installed folder.
if(IS_ABSOLUTE "${AVA_LUA_LMOD_DIR}")
  set(ava_lua_install_dir "${AVA_LUA_LMOD_DIR}")
else()
  set(ava_lua_install_dir "${CMAKE_INSTALL_PREFIX}/${AVA_LUA_LMOD_DIR}")
endif()
target_compile_definitions(avashear_cli PRIVATE
  AVA_LUA_DIR="${PROJECT_SOURCE_DIR}/lua"
  AVA_LUA_INSTALL_DIR="${ava_lua_install_dir}")

if(AVA_READLINE)
  find_path(READLINE_INCLUDE_DIR readline/readline.h)
  find_library(READLINE_LIBRARY readline)
  if(NOT READLINE_INCLUDE_DIR OR NOT READLINE_LIBRARY)
    message(FATAL_ERROR "readline not found: install libreadline-dev "
                        "(Debian), or configure with -DAVA_READLINE=OFF")
  endif()
  target_include_directories(avashear_cli PRIVATE ${READLINE_INCLUDE_DIR})
  target_link_libraries(avashear_cli PRIVATE ${READLINE_LIBRARY})
  target_compile_definitions(avashear_cli PRIVATE AVA_USE_READLINE)
endif()

install(TARGETS avashear_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
