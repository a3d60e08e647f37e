// The check after every step that the run is still a solution: every
// particle's state finite, its depth positive, its position on the sphere,
// and the step's Courant number within twice the --cfl target. A run that
// fails it has blown up: the driver stops (run_driver.hpp, exit status 3).
#pragma once

#include "solver/simulation/simulation.hpp"

#include <optional>
#include <stdexcept>
#include <string>

namespace sphsw {

struct Instability {
  long step = 0;          // the step whose state failed
  double day = 0;         // its time [days]
  long long particle = -1; // global id
  std::string quantity;   // "depth h", "Courant number of the step", ...
  double value = 0;
  std::string rule;       // what it should have been
  std::string text() const; // "step 12, day 0.14: particle 17: depth h = -3 (must be > 0)"
};

// Collective; the same answer on every rank. For several failures, the
// first kind in the order above and then the smallest particle id.
//
// The Courant rule: the step is chosen as cfl H / max(sqrt(g h) + |u|) on
// the state before it; its Courant number measured on the state after it
// (Simulation::last_cfl) is that cfl times the growth of the fastest signal
// speed within the step. A smooth flow changes that speed by O(dt / T) per
// step (T the flow's time scale, many steps). Measured over every step of
// W2, W5, W6, GAL and LSB at 642 particles to day 12 (--diagnostics-every
// 1): at most 1.004 x the target at the default --cfl 0.4, 1.65 x (W5) at
// --cfl 2, the largest the option allows. A factor beyond 2 means a force
// the step does not resolve, and the state is no longer a solution: e.g. a
// contact repulsion of strength 100 over 1.6 spacings, which acts on the
// nearest neighbours of the initial set, gives 13.7 x in the first step at
// --cfl 0.4 and 139 x at --cfl 2.
std::optional<Instability> find_instability(const Simulation& sim);

// The largest growth of the Courant number within one step before a run
// counts as unstable (above).
inline constexpr double courant_growth_limit = 2.0;

} // namespace sphsw
