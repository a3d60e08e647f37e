# The file contract (docs/user/file_contract.md): the grid, the field-file
# writer, the attributes naming what a file holds, provenance. Shared by
# every program that writes field files (sphsw, sphsw-spectral).
sphsw_floor(file_contract
  SOURCES lat_lon_grid.cpp atomic_output.cpp field_file.cpp cell_list_file.cpp provenance.cpp run_attributes.cpp
  LINKS Eigen3::Eigen PkgConfig::NETCDF MPI::MPI_C)
add_dependencies(sphsw_file_contract build_info)
target_include_directories(sphsw_file_contract PRIVATE ${SPHSW_GENERATED})
