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
