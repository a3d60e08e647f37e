// The size of a run file, estimated from its shape alone (no encoding of
// the file): the free-space checks before a run starts and at each write.
// The file's doubles are deflated (level 1 with the shuffle filter,
// field_file.cpp), by a factor that depends on the data; the estimate
// takes the largest measured factor of each kind of variable with a
// margin, so it is above the file's size (never below in every run
// measured) and close to it, unlike the uncompressed size (up to 2.6 times
// the file, which refused runs a disk had room for).
#pragma once

#include <cstddef>

namespace sphsw {

struct RunFileShape {
  std::size_t particles = 0;
  std::size_t outputs = 0;          // time levels of the fields and particles
  std::size_t diagnostics_rows = 0;
  bool vorticity = true;            // zeta on the grid (not in advection-only runs)
  bool topography = false;          // hs on the grid
  std::size_t restart_columns = 16; // the restart group's, at most id, 6 columns and the 9 of the gradient
};

// Bytes of the run file (docs/user/file_contract.md, "Run files").
double estimated_run_file_bytes(const RunFileShape& shape);

} // namespace sphsw
