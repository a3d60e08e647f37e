// Normalised l2 norms of W section 4 on the 1-degree grid, for the tests.
#pragma once

#include "reference/format/lat_lon_grid.hpp"
#include "reference/spectral/spectral_model.hpp"

#include <cmath>
#include <functional>

namespace sphsw::spectral::testing {

inline const format::LatLonGrid& one_degree() {
  static const auto grid = format::LatLonGrid::one_degree(earth::radius);
  return grid;
}

// l2 of the depth against h_exact(X): sqrt(I[(h - hT)^2] / I[hT^2]).
inline double depth_l2(const SynthesisedFields& f, const std::function<double(const Vec3&)>& exact) {
  const auto& g = one_degree();
  double num = 0, den = 0;
  for (std::size_t j = 0; j < g.nlat(); ++j)
    for (std::size_t i = 0; i < g.nlon(); ++i) {
      const double hT = exact(g.position(j, i, earth::radius)), d = f.depth[g.index(j, i)] - hT;
      num += g.row_area[j] * d * d;
      den += g.row_area[j] * hT * hT;
    }
  return std::sqrt(num / den);
}

// l2 of the wind against v_exact(X), |v - vT| pointwise, |vT| the scale.
inline double wind_l2(const SynthesisedFields& f, const std::function<Vec3(const Vec3&)>& exact) {
  const auto& g = one_degree();
  double num = 0, den = 0;
  for (std::size_t j = 0; j < g.nlat(); ++j)
    for (std::size_t i = 0; i < g.nlon(); ++i) {
      const Vec3 vT = exact(g.position(j, i, earth::radius));
      const std::size_t k = g.index(j, i);
      const Vec3 v = f.east[k] * g.east(j, i) + f.north[k] * g.north(j, i);
      num += g.row_area[j] * (v - vT).squaredNorm();
      den += g.row_area[j] * vT.squaredNorm();
    }
  return std::sqrt(num / den);
}

} // namespace sphsw::spectral::testing
