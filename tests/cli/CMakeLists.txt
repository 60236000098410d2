# Command-line behaviour: output formats, exit codes, and one-line errors for bad input.
add_test(NAME cli_tests
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh" "$<TARGET_FILE:casevac>" "${CMAKE_SOURCE_DIR}/assets")
add_test(NAME replicate_tests
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/replicate_test.sh" "$<TARGET_FILE:casevac>")
# The comparison: every method against the exact optimum.
add_test(NAME compare_tests
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/compare_test.sh" "$<TARGET_FILE:casevac>" "${CMAKE_SOURCE_DIR}/assets")
# Fault injection: corrupt run directories, hostile input files and flags, kills.
add_test(NAME fault_tests
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/fault_test.sh" "$<TARGET_FILE:casevac>" "${CMAKE_SOURCE_DIR}/assets")
# Issue 27's probe, a check per finding: depth bombs, clashing outputs, kills at 20 moments,
# corruptions of a run directory, strict flags.
add_test(NAME reliability_tests
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/reliability_test.sh" "$<TARGET_FILE:casevac>" "${CMAKE_SOURCE_DIR}/assets")
# casevac-bench scale on one tiny subset: its lines' shape (the benchmark is release-only).
if(TARGET casevac-bench)
  add_test(NAME bench_scale_tests
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/bench_scale_test.sh" "$<TARGET_FILE:casevac-bench>")
endif()
set_tests_properties(fault_tests PROPERTIES COST 70)
set_tests_properties(reliability_tests PROPERTIES COST 60)
set_tests_properties(replicate_tests PROPERTIES COST 33)
set_tests_properties(cli_tests PROPERTIES COST 25)
set_tests_properties(compare_tests PROPERTIES COST 25)
if(CASEVAC_SANITIZE)
  set_tests_properties(replicate_tests fault_tests compare_tests reliability_tests
                       PROPERTIES ENVIRONMENT "CASEVAC_LIGHT_TESTS=1")
endif()
# Results against stored copies (golden/results/): the release build only, whose floating point
# the copies come from (the sanitizer build runs the same code slower).
if(NOT CASEVAC_SANITIZE)
  add_test(NAME results_tests
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/results_test.sh" "$<TARGET_FILE:casevac>" "${CMAKE_SOURCE_DIR}/assets")
  set_tests_properties(results_tests PROPERTIES COST 25)
endif()
