// The state of every particle in global-id order: what a run file's
// particles group holds at an output time, plus the lagged quantities a
// bitwise restart needs (the accelerations of the last force evaluation,
// which the next half kick uses, and the inputs of the viscosity switch).
#pragma once

#include <cstdint>
#include <vector>

namespace sphsw {

struct ParticleSnapshot {
  double time = 0;     // [s]
  long steps = 0;      // steps since the run's start
  double last_cfl = 0; // Courant number of the last step
  std::vector<std::int64_t> id;
  std::vector<double> x, y, z, u, v, w, m, h;
  std::vector<double> ax, ay, az;          // tangent accelerations of the last evaluation
  std::vector<double> zeta;                // SPH vorticity (empty in advection-only runs)
  std::vector<double> balsara;             // Balsara factor (empty unless that switch)
  std::vector<double> velocity_gradient;   // 9 per particle (empty unless reconstruction)
  std::vector<double> volume;              // advection-only runs: V_i (empty otherwise)
  std::size_t size() const { return id.size(); }
};

} // namespace sphsw
