# The radiosity CLI's report of a solve that did not converge (issue 13).
add_test(NAME radiosity_cli_reports_non_convergence
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_not_converged_test.sh $<TARGET_FILE:illum_cli>
          ${PROJECT_SOURCE_DIR}/tests/scenes/cornell_box.json ${CMAKE_CURRENT_BINARY_DIR}/cli_not_converged)
set_tests_properties(radiosity_cli_reports_non_convergence PROPERTIES LABELS "radiosity;cli")

# Radiosity through the C ABI (libillum.so only): the not-converged status
# and the solution kept across a render, a bake and another camera.
add_executable(radiosity_capi_test radiosity_capi_test.cpp)
target_link_libraries(radiosity_capi_test PRIVATE illum GTest::gtest_main)
target_compile_definitions(radiosity_capi_test PRIVATE ILLUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(radiosity_capi_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "radiosity;capi")
