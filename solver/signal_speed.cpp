#include "solver/signal_speed.hpp"

#include "solver/instruction_set.hpp"
#include "solver/simd_lanes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace sphsw {

double fastest_signal_speed(const Particles& p, double wave) {
  const double *h = p.h.data(), *u = p.u.data(), *v = p.v.data(), *w = p.w.data();
  const std::size_t whole = p.owned / lane_count * lane_count;
  double fastest = 0;
  with_instruction_set(instruction_set_in_use(), [&] {
    Lanes lanes_fastest = broadcast(0.0);
    for (std::size_t first = 0; first < whole; first += lane_count) {
      // Whole-vector loads (lane by lane, each lane's insertion would wait
      // for the last).
      Lanes hl, ul, vl, wl;
      std::memcpy(&hl, h + first, sizeof hl);
      std::memcpy(&ul, u + first, sizeof ul);
      std::memcpy(&vl, v + first, sizeof vl);
      std::memcpy(&wl, w + first, sizeof wl);
      const Lanes speed = lane_sqrt(wave * lane_max(hl, broadcast(0.0))) + lane_sqrt(ul * ul + vl * vl + wl * wl);
      lanes_fastest = lane_max(lanes_fastest, speed);
    }
    for (int l = 0; l < lane_count; ++l) fastest = std::max(fastest, lanes_fastest[l]);
  });
  for (std::size_t i = whole; i < p.owned; ++i) {
    const double speed = std::sqrt(wave * std::max(h[i], 0.0)) + std::sqrt(u[i] * u[i] + v[i] * v[i] + w[i] * w[i]);
    fastest = std::max(fastest, speed);
  }
  return fastest;
}

} // namespace sphsw
