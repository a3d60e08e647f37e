// Fields on the common output grid, by one of two reconstructions
// (sph_scheme.hpp, OutputReconstruction):
// - mls: quadratic moving least squares (mls_reconstruction.hpp), exact for
//   quadratics in the tangent plane of each grid point;
// - shepard: normalised SPH interpolation
//     q(x) = sum_j V_j q_j W(|x - x_j|) / sum_j V_j W(|x - x_j|),  V_j = m_j / h_j,
//   exact for constants only. 'volume', when given, supplies V_j
//   (advection-only runs, where h_j is a tracer that may be zero).
// Vectors are reconstructed as Cartesian 3-vectors and then split into the
// local east and north components.
#pragma once

#include "solver/approximation/kernel.hpp"
#include "solver/file_contract/lat_lon_grid.hpp"
#include "solver/particles/particle_arrays.hpp"
#include "solver/sph/scheme_options.hpp"

#include <vector>

namespace sphsw {

struct GridFields {
  std::vector<double> h, u, v, zeta; // each grid.size(), [lat][lon]
};

GridFields interpolate_to_grid(const Particles& p, const std::vector<double>& zeta,
                               const SphericalKernel& kernel, double radius,
                               const format::LatLonGrid& grid, OutputReconstruction how,
                               double smoothing_length, const std::vector<double>* volume = nullptr);

} // namespace sphsw
