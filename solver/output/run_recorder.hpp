// Collects what a run writes: grid fields and particle snapshots at each
// output time and the diagnostics series, then writes the run file
// (docs/user/file_contract.md: field file plus groups "particles" and "diagnostics").
#pragma once

#include "solver/simulation/diagnostics.hpp"
#include "solver/file_contract/field_file.hpp"
#include "solver/simulation/simulation.hpp"

#include <string>
#include <vector>

namespace sphsw {

class RunRecorder {
public:
  explicit RunRecorder(const Simulation& sim);

  // At an output time (collective). Throws RunUnreconstructable on every
  // rank when the grid depth fails its check (reconstruction_check.hpp).
  void record_output(const Simulation& sim);
  void record_diagnostics(const DiagnosticRecord& d);   // at a diagnostic step
  // An output of a state taken before (root rank: every particle; elsewhere
  // empty, and nothing is recorded); record_output is this of sim.snapshot().
  void record_snapshot(ParticleSnapshot all, const Simulation& sim);

  // This record up to a state that is not an output time (a checkpoint,
  // the last good state of a blown-up run): its first 'diagnostics_rows'
  // rows, then 'state' as its last time (replacing an output at its time,
  // so that times increase strictly), so that the file it writes is a run
  // file whose last particle time is 'state' (sphsw run --restart).
  RunRecorder up_to(const ParticleSnapshot& state, std::size_t diagnostics_rows, const Simulation& sim) const;
  std::size_t outputs() const { return times_.size(); }

  // A resumed run's record: the first 'outputs' time levels (fields and
  // particles) and every diagnostics row of a checkpoint this recorder's
  // up_to() wrote (on the root rank; the others keep nothing). Bitwise the
  // values recorded before it. Throws std::runtime_error naming the file.
  void restore(const std::string& checkpoint, std::size_t outputs, int rank);

  const std::vector<DiagnosticRecord>& diagnostics() const { return diagnostics_; }

  // The bytes write() will take at most (run_file_size.hpp), from this
  // record's shape: what the write checks against the free space.
  std::size_t expected_bytes() const;

  // Writes atomically (on the root rank; the others hold nothing to write);
  // attributes are the caller's (case, method, provenance).
  void write(const std::string& path, format::Attributes attributes, long steps) const;

private:
  void drop_last_level(); // the last output time's fields and particles

  format::LatLonGrid grid_;
  bool topography_;
  std::vector<double> hs_grid_;
  std::vector<double> times_;
  std::vector<double> h_, u_, v_, zeta_;
  bool sim_has_no_vorticity_ = false; // advection-only runs
  // Every particle at each output time, in global-id order; the last one
  // keeps its restart quantities (the restart group), earlier ones drop them.
  std::vector<ParticleSnapshot> snapshots_;
  bool root_ = true;
  std::vector<DiagnosticRecord> diagnostics_;
};

} // namespace sphsw
