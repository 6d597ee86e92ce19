# Host program tests: run bin/avashear through pipes and a pseudo-terminal
# and compare its output, as Lua's own testes/main.lua does.  Each case of
# cli_test.py is one ctest test, cli.<case>.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(WARNING "python3 not found: the host program tests are skipped")
  return()
endif()

set(cli_test ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${cli_test})
execute_process(COMMAND ${Python3_EXECUTABLE} ${cli_test} --list
                OUTPUT_VARIABLE cli_cases OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE cli_list_status)
if(NOT cli_list_status EQUAL 0 OR cli_cases STREQUAL "")
  message(FATAL_ERROR "cannot list the cases of ${cli_test}")
endif()

# Line editing and Tab on a terminal need readline.
if(NOT AVA_READLINE)
  list(REMOVE_ITEM cli_cases terminal)
endif()

foreach(case IN LISTS cli_cases)
  add_test(NAME cli.${case}
           COMMAND ${Python3_EXECUTABLE} ${cli_test}
                   $<TARGET_FILE:avashear_cli> ${case})
  set_tests_properties(cli.${case} PROPERTIES TIMEOUT 120 LABELS cli
    ENVIRONMENT "AVA_TEST_LUA_DIR=${PROJECT_SOURCE_DIR}/lua")
endforeach()

# Sandbox mode (issue 6): sandbox_test.py, one ctest test per case,
# sandbox.<case>.  Under AVA_SANITIZE there is no process data limit, so
# the case that needs it skips that check.
set(sandbox_test ${CMAKE_CURRENT_SOURCE_DIR}/sandbox_test.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${sandbox_test})
execute_process(COMMAND ${Python3_EXECUTABLE} ${sandbox_test} --list
                OUTPUT_VARIABLE sandbox_cases OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE sandbox_list_status)
if(NOT sandbox_list_status EQUAL 0 OR sandbox_cases STREQUAL "")
  message(FATAL_ERROR "cannot list the cases of ${sandbox_test}")
endif()
foreach(case IN LISTS sandbox_cases)
  add_test(NAME sandbox.${case}
           COMMAND ${Python3_EXECUTABLE} ${sandbox_test}
                   $<TARGET_FILE:avashear_cli> ${case})
  set_tests_properties(sandbox.${case} PROPERTIES TIMEOUT 120
    LABELS "cli;sandbox"
    ENVIRONMENT "AVA_TEST_LUA_DIR=${PROJECT_SOURCE_DIR}/lua;AVA_TEST_SANITIZE=${AVA_SANITIZE}")
endforeach()
