# What a run writes: fields on the grid, the run file's recorder, restart files.
sphsw_floor(output SOURCES grid_interpolation.cpp run_recorder.cpp restart_file.cpp
  LINKS sphsw_simulation sphsw_file_contract)
