# Labels: unit (each test a second or two: ctest -L unit), cases (the case
# catalog and its stored references), mpi (run under mpiexec), slow (tens
# of seconds to minutes: ctest -LE slow leaves them out).
include(GoogleTest)
file(GLOB solver_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/solver/test_*.cpp)
if(solver_tests)
  add_executable(solver_tests ${solver_tests} support/gtest_mpi_main.cpp)
  target_link_libraries(solver_tests PRIVATE sphsw_solver GTest::gtest)
  # Accuracy tests score their fields with the validation layer
  # (tests/support/validate_score.hpp).
  target_compile_definitions(solver_tests PRIVATE SPHSW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(solver_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/spectral/CMakeLists.txt)
  add_subdirectory(spectral)
endif()

add_test(NAME cli_contract COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_errors.sh $<TARGET_FILE:sphsw>)
set_tests_properties(cli_contract PROPERTIES LABELS slow)
# Exit 2 for every parse error, --help, --version, progress outside a terminal (issue 14).
add_test(NAME cli_conventions COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_conventions.sh $<TARGET_FILE:sphsw>
         $<TARGET_FILE:sphsw-spectral>)
set_tests_properties(cli_conventions PROPERTIES LABELS unit)

# Benchmarks print figures and are not tests.
add_executable(pair_loop_benchmark benchmarks/pair_loop_benchmark.cpp)
target_link_libraries(pair_loop_benchmark PRIVATE sphsw_solver MPI::MPI_C)

# The case catalog: TOML against the registry, residuals of the analytic
# states, and the stored analytic references (tests/cases).
file(GLOB case_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cases/test_*.cpp)
if(case_tests)
  add_executable(case_tests ${case_tests} support/gtest_mpi_main.cpp)
  target_link_libraries(case_tests PRIVATE sphsw_solver GTest::gtest)
  gtest_discover_tests(case_tests DISCOVERY_TIMEOUT 60)
  # Two labels: gtest_discover_tests cannot pass a list as a property, so
  # they are set on its list of tests (case_tests_TESTS) after discovery.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/case_tests_labels.cmake
       "set_tests_properties(\${case_tests_TESTS} PROPERTIES LABELS \"unit;cases\")\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/case_tests_labels.cmake)
endif()
# The stored analytic references are regenerated and compared to 1e-12.
add_test(NAME analytic_references
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cases/check_analytic_references.py
                 $<TARGET_FILE:sphsw> ${CMAKE_SOURCE_DIR}/reference/analytic)
set_tests_properties(analytic_references PROPERTIES LABELS "cases;slow")
add_test(NAME cases_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cases/test_cases_cli.sh $<TARGET_FILE:sphsw>)
set_tests_properties(cases_cli PROPERTIES LABELS "unit;cases")

# MPI: the parallel parts at 1, 2 and 4 ranks (tests/mpi). Each rank also
# computes the serial answer; the parallel one must equal it bitwise.
find_program(MPIEXEC_PROGRAM NAMES mpiexec mpirun REQUIRED)
add_executable(mpi_tests mpi/test_parallel.cpp support/gtest_mpi_main.cpp)
target_link_libraries(mpi_tests PRIVATE sphsw_solver GTest::gtest)
foreach(ranks 1 2 4)
  # --oversubscribe: more ranks than this machine's cores are fine for tests.
  add_test(NAME mpi_tests_${ranks}_ranks
           COMMAND ${MPIEXEC_PROGRAM} --oversubscribe -n ${ranks} $<TARGET_FILE:mpi_tests>)
  set_tests_properties(mpi_tests_${ranks}_ranks PROPERTIES
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1" PROCESSORS ${ranks}
                       LABELS mpi)
endforeach()
add_test(NAME mpi_w6_rank_counts_and_restart
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_w6_rank_counts.sh $<TARGET_FILE:sphsw> ${MPIEXEC_PROGRAM}
                 ${CMAKE_CURRENT_BINARY_DIR}/mpi_w6_runs)
set_tests_properties(mpi_w6_rank_counts_and_restart PROPERTIES PROCESSORS 2 TIMEOUT 1200 LABELS "mpi;slow")
add_test(NAME mpi_cases_rank_counts_and_restart
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_cases_rank_counts.sh $<TARGET_FILE:sphsw> ${MPIEXEC_PROGRAM}
                 ${CMAKE_CURRENT_BINARY_DIR}/mpi_case_runs)
set_tests_properties(mpi_cases_rank_counts_and_restart PROPERTIES PROCESSORS 2 TIMEOUT 1200 LABELS "mpi;slow")

# Every bad input and fault of the command line, as a table (tests/cli,
# pytest): exit status, the one-line message, and nothing written or lost.
add_test(NAME cli_bad_input
         COMMAND /usr/bin/python3 -m pytest -p no:cacheprovider -q ${CMAKE_CURRENT_SOURCE_DIR}/cli)
set_tests_properties(cli_bad_input PROPERTIES
                     ENVIRONMENT "SPHSW=$<TARGET_FILE:sphsw>;SPHSW_SPECTRAL=$<TARGET_FILE:sphsw-spectral>;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
                     TIMEOUT 900 LABELS slow)

# The solver's folders are floors (solver/CMakeLists.txt): no #include
# upwards, no loose file; and the check itself (tests/structure).
add_test(NAME solver_floors
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/structure/check_solver_floors.py ${PROJECT_SOURCE_DIR}
                 ${SPHSW_SOLVER_FLOORS})
add_test(NAME solver_floors_check
         COMMAND /usr/bin/python3 -m pytest -p no:cacheprovider -q ${CMAKE_CURRENT_SOURCE_DIR}/structure)
set_tests_properties(solver_floors solver_floors_check PROPERTIES LABELS unit)

# A corrupt restart file or checkpoint fails with exit 2, never a crash
# (issue 37): a seeded fuzz of byte flips and truncations, about a minute.
add_test(NAME restart_fuzz
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/restart_fuzz.py $<TARGET_FILE:sphsw>
                 ${CMAKE_CURRENT_BINARY_DIR}/restart_fuzz)
set_tests_properties(restart_fuzz PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
                     PROCESSORS 2 TIMEOUT 300 LABELS slow)
