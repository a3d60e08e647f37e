# The spectral transform reference model (issue 5). Spherical harmonic
# transforms by libsharp (Debian libsharp-dev): stable recursions far past
# T213, vectorised, with its own FFTs; it runs its loops with OpenMP.
pkg_check_modules(SHARP REQUIRED IMPORTED_TARGET libsharp)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# sphsw_file_contract's provenance.cpp includes <mpi.h> from C++, which pulls in
# Open MPI's C++ bindings; they need the C++ MPI library at link time.
find_package(MPI REQUIRED COMPONENTS CXX)
# Debian's libsharp.pc gives no include path; the headers sit in libsharp/.
find_path(SHARP_INCLUDE_DIR sharp.h PATH_SUFFIXES libsharp REQUIRED)

add_library(sphsw_spectral STATIC
  ring_grid.cpp
  harmonic_transform.cpp
  dissipation.cpp
  shallow_water_dynamics.cpp
  semi_implicit_leapfrog.cpp
  lawson_runge_kutta.cpp
  initial_state.cpp
  invariants.cpp
  spectral_model.cpp
  stability_check.cpp
  memory_estimate.cpp
  coefficient_output.cpp)
# The case catalog's headers only (included as "cases/..."): executables link
# the sphsw_cases objects themselves so that every case's registrar is kept.
target_include_directories(sphsw_spectral PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${SHARP_INCLUDE_DIR})
target_link_libraries(sphsw_spectral PUBLIC sphsw_file_contract PkgConfig::SHARP Eigen3::Eigen MPI::MPI_CXX)

add_executable(sphsw-spectral main.cpp)
target_link_libraries(sphsw-spectral PRIVATE sphsw_spectral sphsw_cases CLI11::CLI11 OpenMP::OpenMP_CXX)
include(GNUInstallDirs)
install(TARGETS sphsw-spectral RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
