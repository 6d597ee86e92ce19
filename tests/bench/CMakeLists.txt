# Benchmarks (issue 7): C programs timed by tests/bench/bench.py, which also
# runs the Lua and Python references and prints the table.  Not part of the
# pass/fail suite: nothing here is registered with ctest.  Built only with
# -DAVA_BENCH=ON; the programs land in <build>/bench/.
#
# Two ways in:
#  - from the top level (the project's own build), with the lines
#        option(AVA_BENCH "Build the benchmark programs of tests/bench" OFF)
#        if(AVA_BENCH)
#          add_subdirectory(tests/bench)
#        endif()
#  - standalone, `cmake -S tests/bench -B build-bench`, which builds the
#    whole project (engine, Lua module, host program) below it with the
#    same layout (<build>/bin/avashear, <build>/avashear/core.so), tests off.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.18)
  project(avashear_bench LANGUAGES C)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_C_STANDARD 11)
  set(CMAKE_C_STANDARD_REQUIRED ON)
  add_compile_options(-Wall -Wextra)
  set(AVA_BUILD_TESTS OFF CACHE BOOL "Build the test suite" FORCE)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. project)
  set(AVA_BENCH ON)
endif()

if(NOT AVA_BENCH)
  return()
endif()

set(ava_bench_root ${CMAKE_CURRENT_SOURCE_DIR}/../..)
foreach(prog bench_profiles bench_fit bench_column)
  add_executable(${prog} ${prog}.c)
  target_link_libraries(${prog} PRIVATE avashear m)
  # fixture.h of the C tests: paper constants, Table 1, the closed form.
  target_include_directories(${prog} PRIVATE ${ava_bench_root}/tests/c)
  target_compile_definitions(${prog} PRIVATE
    AVA_TEST_DATA_DIR="${ava_bench_root}/data")
  set_target_properties(${prog} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endforeach()
