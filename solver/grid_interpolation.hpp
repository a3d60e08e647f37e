// Fields on the common output grid by normalised SPH interpolation,
//   q(x) = sum_j V_j q_j W(|x - x_j|) / sum_j V_j W(|x - x_j|),  V_j = m_j / h_j,
// which reproduces constants exactly. 'volume', when given, supplies V_j
// (advection-only runs, where h_j is a tracer that may be zero). Vectors are interpolated as Cartesian
// 3-vectors and then split into the local east and north components.
#pragma once

#include "solver/kernel.hpp"
#include "reference/format/lat_lon_grid.hpp"
#include "solver/particles.hpp"

#include <vector>

namespace sphsw {

struct GridFields {
  std::vector<double> h, u, v, zeta; // each grid.size(), [lat][lon]
};

GridFields interpolate_to_grid(const Particles& p, const std::vector<double>& zeta,
                               const SphericalKernel& kernel, double radius,
                               const format::LatLonGrid& grid,
                               const std::vector<double>* volume = nullptr);

} // namespace sphsw
