# The particle solver, one static library per concept folder. The folders
# are floors: each library links only the floors below it, in the order of
# SPHSW_SOLVER_FLOORS, so that a call upwards fails to link, and
# tests/structure/check_solver_floors.py fails on an #include upwards.
#
#   file_contract  what every file sphsw writes holds (also the spectral model's)
#   base           geometry, SIMD lanes, instruction sets, option names
#   particles      particle arrays, snapshots, the kick and the drift
#   neighbours     the auxiliary spherical cell grid, point search, pair lists
#   parallel       domain decomposition, particle exchange, reproducible sums
#   point_sets     quasi-uniform and jittered point sets on the sphere
#   approximation  kernels, local polynomial fits, MLS reconstruction
#   sph            scheme options and the pair passes, one file per term
#   remap          the remap onto the reference set, the mass fit
#   simulation     the time step, its diagnostics and stability checks
#   output         the run file: grid interpolation, recorder, restart files
#   run            run settings (the option table), the driver, checkpoints
#   cli            the sphsw command (solver/cli; the executable is below)
set(SPHSW_SOLVER_FLOORS file_contract base particles neighbours parallel point_sets approximation sph remap
    simulation output run cli CACHE INTERNAL "the solver's folders, lowest first")

# sphsw_floor(NAME SOURCES ... LINKS ...): the library of folder NAME,
# linking the floors and external targets in LINKS.
function(sphsw_floor name)
  cmake_parse_arguments(F "" "" "SOURCES;LINKS" ${ARGN})
  add_library(sphsw_${name} STATIC ${F_SOURCES})
  target_include_directories(sphsw_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(sphsw_${name} PUBLIC ${F_LINKS})
endfunction()

foreach(floor IN LISTS SPHSW_SOLVER_FLOORS)
  if(NOT floor STREQUAL "cli")
    add_subdirectory(${floor})
  endif()
endforeach()

# Everything a program or a test of the solver links.
add_library(sphsw_solver INTERFACE)
target_link_libraries(sphsw_solver INTERFACE sphsw_run)

# The executable stays at build/solver/sphsw, where every script and the
# comparison of revisions look for it.
add_executable(sphsw cli/main.cpp cli/run_command.cpp cli/reference_command.cpp cli/cases_command.cpp)
target_link_libraries(sphsw PRIVATE sphsw_solver CLI11::CLI11 MPI::MPI_C)
include(GNUInstallDirs)
install(TARGETS sphsw RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
