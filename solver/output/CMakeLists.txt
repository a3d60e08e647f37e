# What a run writes: fields on the grid, the run file's recorder, restart files;
# reading an input file in a child first (a corrupt file fails, never crashes).
sphsw_floor(output SOURCES grid_interpolation.cpp run_recorder.cpp restart_file.cpp isolated_read.cpp
  reconstruction_check.cpp run_file_size.cpp
  LINKS sphsw_simulation sphsw_file_contract)
