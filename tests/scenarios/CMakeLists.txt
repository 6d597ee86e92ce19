# Every scenario runs in the suite and its key numbers are checked against
# independent references (the paper's Table 1, closed-form profiles), and
# the pure-Lua layer (csv, compare, sweep, plot) has its own specs.
#
#   scenario_<name>       check_<name>.lua runs scenarios/<name>.lua in a
#                         stock lua5.4 and asserts its results table
#   scenario_host_<name>  the same scenario through the host program, as a
#                         user runs it: `avashear scenarios/<name>.lua`
#   spec_<module>         spec_<module>.lua: pure Lua, no C module needed
#
# Output (tables, plots) goes to this folder of the build tree.

find_program(AVA_LUA_INTERPRETER NAMES lua5.4 lua-5.4 lua
             DOC "Lua 5.4 interpreter for the scenario checks and specs")

set(ava_scenarios vdls_table1 rheologies rke_profiles front_to_tail
                  profile_factors)
set(ava_scenario_out ${CMAKE_CURRENT_BINARY_DIR}/out)
# The checks put the source tree's lua/ first on package.path and the
# folder given as their third argument on package.cpath: src/lua puts the
# C module at ${CMAKE_BINARY_DIR}/avashear/core.so.
set(ava_cmodule_dir ${CMAKE_BINARY_DIR})

if(AVA_LUA_INTERPRETER)
  foreach(name IN LISTS ava_scenarios)
    add_test(NAME scenario_${name}
             COMMAND ${AVA_LUA_INTERPRETER}
                     ${CMAKE_CURRENT_SOURCE_DIR}/check_${name}.lua
                     ${PROJECT_SOURCE_DIR} ${ava_scenario_out}/${name}
                     ${ava_cmodule_dir})
    set_tests_properties(scenario_${name} PROPERTIES
      LABELS "scenarios" TIMEOUT 300
      FAIL_REGULAR_EXPRESSION "FAILED")
  endforeach()

  foreach(module csv compare sweep plot)
    add_test(NAME spec_${module}
             COMMAND ${AVA_LUA_INTERPRETER}
                     ${CMAKE_CURRENT_SOURCE_DIR}/spec_${module}.lua
                     ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work)
    set_tests_properties(spec_${module} PROPERTIES
      LABELS "scenarios;lua" TIMEOUT 120
      FAIL_REGULAR_EXPRESSION "FAILED")
  endforeach()
else()
  message(WARNING "lua5.4 not found: scenario checks and pure-Lua specs "
                  "are not registered (install the lua5.4 package)")
endif()

if(TARGET avashear_cli)
  foreach(name IN LISTS ava_scenarios)
    add_test(NAME scenario_host_${name}
             COMMAND $<TARGET_FILE:avashear_cli>
                     ${PROJECT_SOURCE_DIR}/scenarios/${name}.lua
                     out=${ava_scenario_out}/host_${name})
    set_tests_properties(scenario_host_${name} PROPERTIES
      LABELS "scenarios;cli" TIMEOUT 300)
  endforeach()
endif()
