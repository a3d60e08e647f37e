#include "solver/grid_interpolation.hpp"

#include "solver/neighbour_grid.hpp"

#include <cmath>
#include <limits>

namespace sphsw {

GridFields interpolate_to_grid(const Particles& p, const std::vector<double>& zeta,
                               const SphericalKernel& kernel, double radius,
                               const format::LatLonGrid& grid, const std::vector<double>* given_volume) {
  const std::size_t n = p.owned;
  std::vector<double> ux(n), uy(n), uz(n), volume(n);
  for (std::size_t j = 0; j < n; ++j) {
    ux[j] = p.x[j] / radius;
    uy[j] = p.y[j] / radius;
    uz[j] = p.z[j] / radius;
    volume[j] = given_volume ? (*given_volume)[j] : p.m[j] / p.h[j];
  }
  const double rho = kernel.support() / radius;
  const NeighbourGrid search(ux.data(), uy.data(), uz.data(), n, rho);
  GridFields out;
  const std::size_t cells = grid.size();
  out.h.resize(cells);
  out.u.resize(cells);
  out.v.resize(cells);
  out.zeta.resize(cells);
  const bool have_zeta = zeta.size() >= n;
  for (std::size_t a = 0; a < grid.nlat(); ++a) {
    for (std::size_t b = 0; b < grid.nlon(); ++b) {
      const Vec3 q = grid.position(a, b, 1.0);
      double wsum = 0, hsum = 0, zsum = 0;
      Vec3 usum = Vec3::Zero();
      search.for_each_within(q, rho, [&](std::size_t j) {
        const Vec3 nj(ux[j], uy[j], uz[j]);
        const double w = volume[j] * kernel.value(radius * std::atan2(q.cross(nj).norm(), q.dot(nj)));
        wsum += w;
        hsum += w * p.h[j];
        usum += w * p.velocity(j);
        if (have_zeta) zsum += w * zeta[j];
      });
      const std::size_t k = grid.index(a, b);
      if (wsum > 0) {
        out.h[k] = hsum / wsum;
        const Vec3 U = usum / wsum;
        out.u[k] = U.dot(grid.east(a, b));
        out.v[k] = U.dot(grid.north(a, b));
        out.zeta[k] = have_zeta ? zsum / wsum : std::numeric_limits<double>::quiet_NaN();
      } else {
        // No particle within the support: a hole in the particle set. NaN
        // makes the validation fail loudly instead of scoring a made-up value.
        out.h[k] = out.u[k] = out.v[k] = out.zeta[k] = std::numeric_limits<double>::quiet_NaN();
      }
    }
  }
  return out;
}

} // namespace sphsw
