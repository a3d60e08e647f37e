#include "solver/sph/signal_speed.hpp"

#include "solver/base/instruction_set.hpp"
#include "solver/base/simd_lanes.hpp"

#include <algorithm>

namespace sphsw {

double fastest_signal_speed(const Particles& p, double wave) {
  const double *h = p.h.data(), *u = p.u.data(), *v = p.v.data(), *w = p.w.data();
  double fastest = 0;
  with_instruction_set(instruction_set_in_use(), [&] {
    Lanes lanes_fastest = broadcast(0.0);
    for (std::size_t first = 0; first < p.owned; first += lane_count) {
      // Padding lanes: a particle at rest with no depth, speed 0.
      const int lanes = static_cast<int>(std::min<std::size_t>(lane_count, p.owned - first));
      const Lanes hl = load_lanes(h, first, lanes, 0.0), ul = load_lanes(u, first, lanes, 0.0),
                  vl = load_lanes(v, first, lanes, 0.0), wl = load_lanes(w, first, lanes, 0.0);
      const Lanes speed = lane_sqrt(wave * lane_max(hl, broadcast(0.0))) + lane_sqrt(ul * ul + vl * vl + wl * wl);
      lanes_fastest = lane_max(lanes_fastest, speed);
    }
    for (int l = 0; l < lane_count; ++l) fastest = std::max(fastest, lanes_fastest[l]);
  });
  return fastest;
}

} // namespace sphsw
