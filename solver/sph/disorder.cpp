#include "solver/sph/disorder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sphsw {

void particle_disorder(const Particles& p, const PairGeometry& g, double w0, double H, double radius,
                       std::vector<double>& deviation, std::vector<double>& moment, std::vector<double>& nearest) {
  if (!g.complete()) throw std::logic_error("particle_disorder: the pair geometry has no c_ij, q_ij");
  deviation.assign(p.owned, 0.0);
  moment.assign(p.owned, 0.0);
  nearest.assign(p.owned, 0.0);
  const double inv_a = 1.0 / radius;
  for (std::size_t i = 0; i < p.owned; ++i) {
    const double xi = p.x[i] * inv_a, yi = p.y[i] * inv_a, zi = p.z[i] * inv_a;
    double sum = p.m[i] / p.h[i] * w0, mx = 0, my = 0, mz = 0, closest = -1;
    for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) {
      const std::size_t j = g.index[k];
      const double Vj = p.m[j] / p.h[j], c = g.cos_angle[k], q = g.dw_over_sin[k];
      sum += Vj * g.w[k];
      mx += Vj * q * (c * xi - p.x[j] * inv_a);
      my += Vj * q * (c * yi - p.y[j] * inv_a);
      mz += Vj * q * (c * zi - p.z[j] * inv_a);
      closest = std::max(closest, c);
    }
    deviation[i] = sum - 1.0;
    moment[i] = H * std::sqrt(mx * mx + my * my + mz * mz);
    nearest[i] = closest > -1 ? radius * std::acos(std::min(closest, 1.0)) : 0.0;
  }
}

} // namespace sphsw
