# Fuzzing (see README.md in this folder).
#
#   fuzz_<name>_replay   any C compiler: replays the seed corpus corpus/<name>
#                        and the fixed regressions regressions/<name>; ctest
#                        test fuzz_replay_<name> (label "fuzz")
#   fuzz_<name>          with -DAVA_FUZZ=ON and clang only: the libFuzzer
#                        binary, linked with a copy of the engine built with
#                        coverage instrumentation, ASan and UBSan
#
# scripts/fuzz.sh configures build-fuzz/ with -DAVA_FUZZ=ON and runs each
# fuzz_<name> for a bounded time.
option(AVA_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)

if(AVA_FUZZ AND NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "AVA_FUZZ=ON needs clang for libFuzzer "
                      "(configure with CC=clang; the compiler is ${CMAKE_C_COMPILER_ID})")
endif()

set(ava_fuzz_flags -fsanitize=address,undefined -fno-sanitize-recover=all
                   -fno-omit-frame-pointer)

if(AVA_FUZZ)
  # The engine once more, instrumented for coverage feedback (the normal
  # avashear library stays as configured).
  get_target_property(ava_core_sources avashear SOURCES)
  get_target_property(ava_core_dir avashear SOURCE_DIR)
  list(TRANSFORM ava_core_sources PREPEND "${ava_core_dir}/")
  add_library(avashear_fuzzcov STATIC ${ava_core_sources})
  target_include_directories(avashear_fuzzcov PUBLIC ${PROJECT_SOURCE_DIR}/include)
  find_package(Threads REQUIRED)   # imported targets are scoped to their folder
  target_link_libraries(avashear_fuzzcov PUBLIC GSL::gsl Threads::Threads m)
  target_compile_options(avashear_fuzzcov PRIVATE -fsanitize=fuzzer-no-link ${ava_fuzz_flags})
endif()

# ava_fuzz_harness(NAME name REPLAY_LIBS libs... FUZZ_LIBS libs...)
# fuzz_<name>.c defines LLVMFuzzerTestOneInput; REPLAY_LIBS link the replay
# driver, FUZZ_LIBS (instrumented) the libFuzzer binary.
function(ava_fuzz_harness)
  cmake_parse_arguments(H "" "NAME" "REPLAY_LIBS;FUZZ_LIBS" ${ARGN})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${H_NAME}.c)
  add_executable(fuzz_${H_NAME}_replay ${src} replay_main.c)
  target_include_directories(fuzz_${H_NAME}_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${H_NAME}_replay PRIVATE ${H_REPLAY_LIBS})
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${H_NAME})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${H_NAME})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${H_NAME})
  endif()
  add_test(NAME fuzz_replay_${H_NAME} COMMAND fuzz_${H_NAME}_replay ${inputs})
  set_tests_properties(fuzz_replay_${H_NAME} PROPERTIES LABELS "fuzz" TIMEOUT 300)
  if(AVA_FUZZ)
    add_executable(fuzz_${H_NAME} ${src})
    target_include_directories(fuzz_${H_NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_options(fuzz_${H_NAME} PRIVATE -fsanitize=fuzzer ${ava_fuzz_flags})
    target_link_options(fuzz_${H_NAME} PRIVATE -fsanitize=fuzzer ${ava_fuzz_flags})
    target_link_libraries(fuzz_${H_NAME} PRIVATE ${H_FUZZ_LIBS})
  endif()
endfunction()

# 1. The engine: random parameter sets to every solver (fuzz_engine.c).
ava_fuzz_harness(NAME engine REPLAY_LIBS avashear m FUZZ_LIBS avashear_fuzzcov m)

# 2. The Lua binding in sandbox mode (fuzz_lua_sandbox.c, README.md): Lua
#    chunks in the in-process sandbox; the sandbox library and the
#    instrumented binding are set up in fuzz_lua_sandbox.cmake.
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz_lua_sandbox.cmake)
