# The file contract (docs/user/file_contract.md): the grid, the field-file
# writer, the attributes naming what a file holds, provenance, the shell
# quoting of the recorded command line, the output days a time axis holds,
# the JSON text of machine output, round-trip number text, the memory a process can still have.
# Shared by every program that writes field files (sphsw, sphsw-spectral).
sphsw_floor(file_contract
  SOURCES lat_lon_grid.cpp atomic_output.cpp field_file.cpp cell_list_file.cpp provenance.cpp run_attributes.cpp
          shell_quote.cpp json_text.cpp number_text.cpp output_days.cpp available_memory.cpp
  LINKS Eigen3::Eigen PkgConfig::NETCDF MPI::MPI_C)
add_dependencies(sphsw_file_contract build_info)
target_include_directories(sphsw_file_contract PRIVATE ${SPHSW_GENERATED})
