#include "solver/output/run_file_size.hpp"

namespace sphsw {

namespace {
// Compressed over raw bytes, measured per variable of run files (N = 642,
// every case's default run and W2 --eta 0.8, zlib level 1 on the shuffled
// chunk, which agrees with the files' sizes to their fixed overhead):
// particle columns 0.79-0.92, grid fields 0.57-0.86 (0.86: the nonsense
// fields of W2 --eta 0.8), ids 0.065, cell_area 0.010, hs 0.018. Random
// doubles of a wide range do not compress (1.0002): a field would have to
// be noise for the file to exceed 0.95.
constexpr double doubles = 0.95, ids = 0.10, smooth_static = 0.10;
// The file's own structure (HDF5 object headers, attributes, chunk
// indices): measured 150-155 kB in every file above.
constexpr double overhead = 300e3;
constexpr double grid_cells = 360.0 * 180.0;
} // namespace

double estimated_run_file_bytes(const RunFileShape& s) {
  const double n = static_cast<double>(s.particles), t = static_cast<double>(s.outputs);
  const double fields = (s.vorticity ? 4.0 : 3.0) * t * grid_cells * 8 * doubles;
  const double statics = (1.0 + (s.topography ? 1.0 : 0.0)) * grid_cells * 8 * smooth_static + 3 * 360 * 8 * 2;
  const double particles = t * n * (8 * 8 * doubles + 8 * ids) + 16 * t * 8;
  const double restart = n * 8 * (ids + static_cast<double>(s.restart_columns > 0 ? s.restart_columns - 1 : 0) * doubles);
  const double diagnostics = static_cast<double>(s.diagnostics_rows) * 16 * 8;
  return overhead + fields + statics + particles + restart + diagnostics;
}

} // namespace sphsw
