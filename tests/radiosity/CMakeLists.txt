# The radiosity CLI's report of a solve that did not converge (issue 13).
add_test(NAME radiosity_cli_reports_non_convergence
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_not_converged_test.sh $<TARGET_FILE:illum_cli>
          ${PROJECT_SOURCE_DIR}/tests/scenes/cornell_box.json ${CMAKE_CURRENT_BINARY_DIR}/cli_not_converged)
set_tests_properties(radiosity_cli_reports_non_convergence PROPERTIES LABELS "radiosity;cli")
