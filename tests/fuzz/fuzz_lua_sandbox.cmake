# 2. The Lua binding in sandbox mode (fuzz_lua_sandbox.c, README.md):
#    Lua chunks run in the in-process sandbox of src/cli/sandbox.c, with the
#    pure-Lua modules of the source tree.  The harness provides what the
#    host program (avashear.c) gives sandbox.c: host_interrupted,
#    host_progname, host_message and host_setpath.
set(ava_sandbox_source ${PROJECT_SOURCE_DIR}/src/cli/sandbox.c)

# The sandbox as a library of its own, for the replay driver (any compiler).
add_library(avashear_sandbox_fuzz STATIC ${ava_sandbox_source})
target_include_directories(avashear_sandbox_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/src/cli)
target_link_libraries(avashear_sandbox_fuzz PUBLIC avashear_lua avashear PkgConfig::LUA m)

if(AVA_FUZZ)
  # The binding and the sandbox once more, instrumented, over the
  # instrumented engine.  liblua stays Debian's (no source to instrument):
  # its own code gives no coverage, but ASan still sees its heap.
  get_target_property(ava_lua_sources avashear_lua_objects SOURCES)
  get_target_property(ava_lua_dir avashear_lua_objects SOURCE_DIR)
  list(TRANSFORM ava_lua_sources PREPEND "${ava_lua_dir}/")
  add_library(avashear_lua_fuzzcov STATIC ${ava_lua_sources} ${ava_sandbox_source})
  target_include_directories(avashear_lua_fuzzcov PUBLIC ${ava_lua_dir}
                             ${PROJECT_SOURCE_DIR}/src/cli)
  target_link_libraries(avashear_lua_fuzzcov PUBLIC avashear_fuzzcov PkgConfig::LUA m)
  target_compile_options(avashear_lua_fuzzcov PRIVATE -fsanitize=fuzzer-no-link ${ava_fuzz_flags})
endif()

ava_fuzz_harness(NAME lua_sandbox
                 REPLAY_LIBS avashear_sandbox_fuzz
                 FUZZ_LIBS avashear_lua_fuzzcov)
foreach(t fuzz_lua_sandbox_replay fuzz_lua_sandbox)
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE AVA_LUA_DIR="${PROJECT_SOURCE_DIR}/lua")
    target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/src/cli)
  endif()
endforeach()
