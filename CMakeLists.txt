# avashear: one build for the engine library, the Lua module, the host
# program and the tests.
cmake_minimum_required(VERSION 3.18)
project(avashear VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(AVA_WERROR "Treat warnings as errors" OFF)
option(AVA_BUILD_TESTS "Build the test suite" ON)
option(AVA_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

add_compile_options(-Wall -Wextra)
if(AVA_WERROR)
  add_compile_options(-Werror)
endif()
if(AVA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
find_package(GSL REQUIRED)
pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4)

# Where the Lua module and the pure-Lua files live, in the build tree and
# once installed (the Debian layout of lua5.4's default search path).
set(AVA_LUA_CMOD_DIR "${CMAKE_INSTALL_LIBDIR}/lua/5.4" CACHE STRING
    "Install folder for the Lua C module, relative to the prefix")
set(AVA_LUA_LMOD_DIR "${CMAKE_INSTALL_DATADIR}/lua/5.4" CACHE STRING
    "Install folder for the pure-Lua modules, relative to the prefix")

add_subdirectory(src/core)
add_subdirectory(src/lua)
add_subdirectory(src/cli)

if(AVA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

option(AVA_BENCH "Build the benchmark programs of tests/bench (scripts/bench.sh)" OFF)
if(AVA_BENCH)
  add_subdirectory(tests/bench)
endif()

install(DIRECTORY include/avashear DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY lua/avashear DESTINATION ${AVA_LUA_LMOD_DIR})
configure_file(avashear.pc.in avashear.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/avashear.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
