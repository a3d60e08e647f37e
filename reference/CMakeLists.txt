# The file contract (docs/file_contract.md): grid, field-file writer, the
# attributes naming what a file holds, provenance.
# Shared by every part that writes field files.
add_library(sphsw_format STATIC
  format/lat_lon_grid.cpp
  format/atomic_output.cpp
  format/field_file.cpp
  format/provenance.cpp
  format/run_attributes.cpp)
add_dependencies(sphsw_format build_info)
target_include_directories(sphsw_format PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${SPHSW_GENERATED})
target_link_libraries(sphsw_format PUBLIC Eigen3::Eigen PkgConfig::NETCDF MPI::MPI_C)

# The spectral transform reference model (issue 5).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/spectral/CMakeLists.txt)
  add_subdirectory(spectral)
endif()

# The stored references, for an installed validate (share/sphsw/reference).
include(GNUInstallDirs)
install(DIRECTORY analytic data DESTINATION ${CMAKE_INSTALL_DATADIR}/sphsw/reference
        FILES_MATCHING PATTERN "*.nc" PATTERN "spectral_rerun_*" EXCLUDE) # a test file, no reference
