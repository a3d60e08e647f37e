#include "solver/sph/twicing.hpp"

#include "solver/approximation/mls_constant_weights.hpp"
#include "solver/base/geometry.hpp"
#include "solver/base/instruction_set.hpp"

#include <algorithm>

namespace sphsw {

std::size_t twice_at_particles(const Particles& p, const PairGeometry& g, double self_weight, double radius,
                               double smoothing_length, int degree,
                               const std::vector<const std::vector<double>*>& fields,
                               std::vector<std::vector<double>>& twiced) {
  twiced.assign(fields.size(), std::vector<double>(p.owned));
  const double inv_s = radius / smoothing_length;
  std::size_t fallbacks = 0;
  with_instruction_set(instruction_set_in_use(), [&] {
    MlsNeighbourhood h[lane_count];
    std::vector<double> weight[lane_count];
    MlsScratch scratch;
    for (std::size_t first = 0; first < p.owned; first += lane_count) {
      const int lanes = static_cast<int>(std::min<std::size_t>(lane_count, p.owned - first));
      for (int l = 0; l < lanes; ++l) {
        // The query and the unit vectors as MlsReconstruction has them
        // (position / a), its tangent coordinates (offsets from the query).
        const std::size_t i = first + static_cast<std::size_t>(l);
        const double qx = p.x[i] / radius, qy = p.y[i] / radius, qz = p.z[i] / radius;
        const TangentFrame frame(Vec3(qx, qy, qz));
        const double e1x = frame.e1.x(), e1y = frame.e1.y(), e1z = frame.e1.z();
        const double e2x = frame.e2.x(), e2y = frame.e2.y(), e2z = frame.e2.z();
        MlsNeighbourhood& n = h[l];
        const std::size_t most = g.start[i + 1] - g.start[i] + 1;
        n.index.resize(most), n.w.resize(most), n.xi.resize(most), n.eta.resize(most);
        n.index[0] = static_cast<std::uint32_t>(i), n.w[0] = self_weight, n.xi[0] = n.eta[0] = 0.0;
        std::size_t m = 1;
        for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) {
          const std::uint32_t j = g.index[k];
          const double dx = p.x[j] / radius - qx, dy = p.y[j] / radius - qy, dz = p.z[j] / radius - qz;
          n.index[m] = j;
          n.w[m] = g.w[k];
          n.xi[m] = (dx * e1x + dy * e1y + dz * e1z) * inv_s;
          n.eta[m] = (dx * e2x + dy * e2y + dz * e2z) * inv_s;
          m += g.w[k] > 0; // a pair at the support's edge (W = 0) is no sample
        }
        n.index.resize(m), n.w.resize(m), n.xi.resize(m), n.eta.resize(m);
      }
      fallbacks += mls_constant_weights(degree, h, lanes, weight, scratch);
      for (int l = 0; l < lanes; ++l) {
        const std::size_t i = first + static_cast<std::size_t>(l);
        for (std::size_t f = 0; f < fields.size(); ++f) {
          const std::vector<double>& values = *fields[f];
          double fitted = 0;
          for (std::size_t t = 0; t < h[l].index.size(); ++t) fitted += weight[l][t] * values[h[l].index[t]];
          twiced[f][i] = 2 * values[i] - fitted;
        }
      }
    }
  });
  return fallbacks;
}

} // namespace sphsw
