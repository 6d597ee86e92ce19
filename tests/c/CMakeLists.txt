# C tests of the engine: one executable per concept, each run by ctest.

# ava_add_c_test(name): builds test_<name>.c against the engine and
# registers it as ctest test "c_<name>" (select them all with
# `ctest -L engine` or `ctest -R '^c_'`).
function(ava_add_c_test name)
  add_executable(test_${name} test_${name}.c)
  target_link_libraries(test_${name} PRIVATE avashear m)
  # The tests read the paper's Table 1 from the source tree.
  target_compile_definitions(test_${name} PRIVATE
    AVA_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  add_test(NAME c_${name} COMMAND test_${name})
  set_tests_properties(c_${name} PROPERTIES LABELS "engine" TIMEOUT 120)
endfunction()

ava_add_c_test(newtonian)
ava_add_c_test(bingham)
ava_add_c_test(bagnold)
ava_add_c_test(mu_i)
ava_add_c_test(coulomb_viscous)
ava_add_c_test(rke_exponential)
ava_add_c_test(energy)
ava_add_c_test(buser_bartelt)
ava_add_c_test(custom)
ava_add_c_test(power_law)
ava_add_c_test(balance)
ava_add_c_test(policy)
ava_add_c_test(convergence)
ava_add_c_test(calibrate)
ava_add_c_test(interpolate)
ava_add_c_test(diffusive)
ava_add_c_test(bad_input)
ava_add_c_test(silent)
ava_add_c_test(fit)
ava_add_c_test(column)
ava_add_c_test(batch)
