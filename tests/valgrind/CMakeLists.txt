# valgrind memcheck of the host program: the REPL fed through a pipe
# (repl_session.lua) and every scenario in scenarios/, each one ctest test
# valgrind.<case> (label "valgrind"; `ctest -L valgrind`, or `-LE valgrind`
# to leave them out).  Any invalid access, uninitialised value or leak
# (definite, indirect, possible) fails the test; see memcheck.sh.
#
# Registered only when valgrind is installed (sh scripts/setup-debian.sh
# --dev) and the build has no sanitizers (valgrind and ASan do not mix).
option(AVA_VALGRIND_TESTS "Run the REPL and the scenarios under valgrind memcheck in ctest" ON)
if(NOT AVA_VALGRIND_TESTS)
  return()
endif()
find_program(AVA_VALGRIND valgrind DOC "valgrind, for the memcheck tests")
if(NOT AVA_VALGRIND)
  message(STATUS "valgrind not found: the memcheck tests are not registered "
                 "(sh scripts/setup-debian.sh --dev installs it)")
  return()
endif()
if(AVA_SANITIZE)
  message(STATUS "AVA_SANITIZE=ON: the memcheck tests are not registered")
  return()
endif()
if(NOT TARGET avashear_cli)
  return()
endif()

file(GLOB ava_vg_scenarios RELATIVE ${PROJECT_SOURCE_DIR}/scenarios
     CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.lua)
set(ava_vg_cases repl)
foreach(file IN LISTS ava_vg_scenarios)
  get_filename_component(name ${file} NAME_WE)
  list(APPEND ava_vg_cases scenario:${name})
endforeach()

foreach(case IN LISTS ava_vg_cases)
  string(REPLACE ":" "." test_name "valgrind.${case}")
  add_test(NAME ${test_name}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/memcheck.sh
                   $<TARGET_FILE:avashear_cli> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work ${case})
  set_tests_properties(${test_name} PROPERTIES LABELS "valgrind" TIMEOUT 1500)
endforeach()
