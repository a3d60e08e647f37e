#include "solver/output/grid_interpolation.hpp"

#include "solver/approximation/mls_reconstruction.hpp"
#include "solver/neighbours/neighbour_grid.hpp"

#include <cmath>
#include <limits>

namespace sphsw {

namespace {

GridFields mls_to_grid(const Particles& p, const std::vector<double>& zeta_in, const SphericalKernel& kernel,
                       double radius, const format::LatLonGrid& grid, double smoothing_length, bool twicing) {
  const std::size_t n = p.owned;
  std::vector<Vec3> unit(n);
  for (std::size_t j = 0; j < n; ++j) unit[j] = p.position(j) / radius;
  const MlsReconstruction mls(unit, kernel, radius, smoothing_length, 2);
  const bool have_zeta = zeta_in.size() >= n;
  // The particles' own values (ghosts, if any, beyond 'owned' left out).
  auto owned = [&](const std::vector<double>& f) {
    return std::vector<double>(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(n));
  };
  std::vector<double> depth = owned(p.h), u = owned(p.u), v = owned(p.v), w = owned(p.w);
  std::vector<double> zeta = have_zeta ? owned(zeta_in) : std::vector<double>();
  // The output's twicing (sph_scheme.hpp): the fit's smoothing bias is not
  // in the output fields either.
  if (twicing) {
    std::vector<std::vector<double>*> fields{&depth, &u, &v, &w};
    if (have_zeta) fields.push_back(&zeta);
    mls.twice(fields);
  }
  GridFields out;
  out.h.resize(grid.size());
  out.u.resize(grid.size());
  out.v.resize(grid.size());
  out.zeta.resize(grid.size());
  std::vector<Vec3> queries;
  std::vector<std::pair<std::size_t, std::size_t>> at; // (a, b) of each query
  for (std::size_t a = 0; a < grid.nlat(); ++a)
    for (std::size_t b = 0; b < grid.nlon(); ++b) {
      queries.push_back(grid.position(a, b, 1.0));
      at.emplace_back(a, b);
    }
  mls.weights_at(queries, [&](std::size_t q, const std::vector<std::uint32_t>& index,
                              const std::vector<double>& weight) {
    const auto [a, b] = at[q];
    const std::size_t k = grid.index(a, b);
    if (index.empty()) {
      // A hole in the particle set: NaN fails the validation loudly.
      out.h[k] = out.u[k] = out.v[k] = out.zeta[k] = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    double h = 0, z = 0;
    Vec3 U = Vec3::Zero();
    for (std::size_t t = 0; t < index.size(); ++t) {
      const std::size_t j = index[t];
      h += weight[t] * depth[j];
      U += weight[t] * Vec3(u[j], v[j], w[j]);
      if (have_zeta) z += weight[t] * zeta[j];
    }
    out.h[k] = h;
    out.u[k] = U.dot(grid.east(a, b));
    out.v[k] = U.dot(grid.north(a, b));
    out.zeta[k] = have_zeta ? z : std::numeric_limits<double>::quiet_NaN();
  });
  return out;
}

} // namespace

GridFields interpolate_to_grid(const Particles& p, const std::vector<double>& zeta,
                               const SphericalKernel& kernel, double radius,
                               const format::LatLonGrid& grid, OutputReconstruction how,
                               double smoothing_length, const std::vector<double>* given_volume) {
  if (how == OutputReconstruction::mls || how == OutputReconstruction::twicing)
    return mls_to_grid(p, zeta, kernel, radius, grid, smoothing_length, how == OutputReconstruction::twicing);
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
