# Tests of the spectral transform reference model (issue 5). The long
# verification runs are convergence_study.py, a documented command
# (docs/design/spectral_model.md), not ctest.
add_executable(spectral_tests
  test_harmonic_transform.cpp
  test_steady_states.cpp
  test_time_convergence.cpp
  test_case_residuals.cpp
  test_stored_reference.cpp)
target_link_libraries(spectral_tests PRIVATE sphsw_spectral sphsw_cases GTest::gtest_main)
# SPHSW_SOURCE_DIR: the tests score their fields with the validation layer
# (tests/support/validate_score.hpp).
target_compile_definitions(spectral_tests PRIVATE
  SPHSW_REFERENCE_DATA="${PROJECT_SOURCE_DIR}/reference/data" SPHSW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(spectral_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT OMP_NUM_THREADS=1 LABELS unit)

# The command line: bad input gives one line "sphsw-spectral: error: ..."
# (CLI11's own message for parse errors) and a non-zero exit; the shell
# wrapper prints the exit status so that both are checked.
function(spectral_cli_rejects name pattern)
  add_test(NAME spectral_cli_${name}
           COMMAND sh -c "\"$0\" \"$@\" 2>&1; echo exit=$?" $<TARGET_FILE:sphsw-spectral> run ${ARGN})
  set_tests_properties(spectral_cli_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${pattern}.*exit=[1-9]" LABELS unit)
endfunction()
set(x ${CMAKE_CURRENT_BINARY_DIR}/cli_test.nc)
spectral_cli_rejects(unknown_case "error: unknown case 'W99'" --case W99 --out ${x})
spectral_cli_rejects(output_day_outside_run "error: output day 2 lies outside" --case W2 --days 1 --output-days 2 --out ${x})
spectral_cli_rejects(missing_directory "error: output directory '/nonexistent/dir' does not exist" --case W2 --out /nonexistent/dir/x.nc)
spectral_cli_rejects(dt_not_dividing "error: output day 1 is not a whole number of steps" --case W2 --days 1 --dt 7 --out ${x})
spectral_cli_rejects(truncation_range "truncation" --case W2 --truncation 0 --out ${x})
spectral_cli_rejects(missing_case "case is required" --out ${x})
spectral_cli_rejects(bad_scheme "scheme" --case W2 --scheme euler --out ${x})
spectral_cli_rejects(perturbed_on_w5 "error: case W5 takes no --perturbed" --case W5 --perturbed --out ${x})
spectral_cli_rejects(not_a_spectral_case "error: case W3 is not one the spectral model runs" --case W3 --out ${x})
add_test(NAME spectral_cli_help COMMAND sphsw-spectral run --help)
add_test(NAME spectral_cli_w2_run COMMAND sphsw-spectral run --case W2 --truncation 21 --days 1 --quiet
         --out ${CMAKE_CURRENT_BINARY_DIR}/w2_T21.nc)
set_tests_properties(spectral_cli_help spectral_cli_w2_run PROPERTIES LABELS unit)

# The cross-model test: sphsw-spectral at NCAR STSWM's settings against
# STSWM's own T213 fields (tests/spectral/stswm/), W5 day 5 and W6 day 7.
# About two minutes on one core.
add_test(NAME spectral_agrees_with_stswm
         COMMAND /usr/bin/python3 -m pytest -p no:cacheprovider -q -s ${CMAKE_CURRENT_SOURCE_DIR}/test_stswm_agreement.py)
set_tests_properties(spectral_agrees_with_stswm PROPERTIES
                     ENVIRONMENT "SPHSW_SPECTRAL=$<TARGET_FILE:sphsw-spectral>;OMP_NUM_THREADS=1"
                     TIMEOUT 900 LABELS "spectral;slow")

# The error estimate of a stored reference (reference/spectral/reference_error.py)
# against the actual error, on a small W5 ladder. About 30 s.
add_test(NAME spectral_reference_error_estimate
         COMMAND /usr/bin/python3 -m pytest -p no:cacheprovider -q ${CMAKE_CURRENT_SOURCE_DIR}/test_reference_error.py)
set_tests_properties(spectral_reference_error_estimate PROPERTIES
                     ENVIRONMENT "SPHSW_SPECTRAL=$<TARGET_FILE:sphsw-spectral>;OMP_NUM_THREADS=1"
                     TIMEOUT 600 LABELS "spectral;slow")
