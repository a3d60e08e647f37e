add_library(sphsw_solver STATIC
  kernel.cpp
  particle_set.cpp
  cell_grid.cpp
  neighbour_grid.cpp
  domain_decomposition.cpp
  particle_exchange.cpp
  reproducible_sum.cpp
  neighbour_list.cpp
  particles.cpp
  instruction_set.cpp
  pair_interactions.cpp
  particle_motion.cpp
  signal_speed.cpp
  mls_reconstruction.cpp
  remapping.cpp
  mass_fit.cpp
  diagnostics.cpp
  simulation.cpp
  grid_interpolation.cpp
  run_recorder.cpp
  restart_file.cpp
  run_settings.cpp
  run_driver.cpp
  memory_estimate.cpp
  stability_check.cpp)
target_include_directories(sphsw_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sphsw_solver PUBLIC sphsw_cases sphsw_format Eigen3::Eigen MPI::MPI_C)

add_executable(sphsw cli/main.cpp cli/run_command.cpp cli/reference_command.cpp cli/cases_command.cpp)
target_link_libraries(sphsw PRIVATE sphsw_solver CLI11::CLI11 MPI::MPI_C)
include(GNUInstallDirs)
install(TARGETS sphsw RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
