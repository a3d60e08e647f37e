// The surface divergence of the velocity by the least-squares weights.
#pragma once

#include "solver/particles/particle_arrays.hpp"
#include "solver/sph/pair_geometry.hpp"

#include <cstddef>
#include <vector>

namespace sphsw {

// Surface divergence of the velocity at the owned particles by the
// least-squares weights: div_s u_i = sum_j g_ij . (u_j - u_i), the trace of
// the tangent gradient of the Cartesian components (exact for tangent u: the
// curvature term u . n vanishes).
void surface_divergence(const Particles& p, const PairGeometry& geometry, std::vector<double>& divergence);

// The same for owned i = begin .. end - 1 only, into divergence[i]: inline,
// so that the sweep of pair_and_gradient_weights() computes each chunk's
// divergence in its own instruction-set variant.
inline void surface_divergence_over(const Particles& p, const PairGeometry& g, std::size_t begin, std::size_t end,
                                    double* divergence) {
  for (std::size_t i = begin; i < end; ++i) {
    double sum = 0;
    for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) {
      const std::size_t j = g.index[k];
      sum += g.gx[k] * (p.u[j] - p.u[i]) + g.gy[k] * (p.v[j] - p.v[i]) + g.gz[k] * (p.w[j] - p.w[i]);
    }
    divergence[i] = sum;
  }
}

} // namespace sphsw
