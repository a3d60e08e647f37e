#include "reference/spectral/initial_state.hpp"

#include <algorithm>
#include <cmath>

namespace sphsw::spectral {

namespace {

template <class Depth, class Wind>
SpectralCase analysed_state(const Case& c, const HarmonicTransform& transform, Depth&& depth, Wind&& velocity) {
  const RingGrid& g = transform.grid();
  const double a = transform.radius();
  GridValues east(g.size()), north(g.size()), geopotential(g.size()), surface(g.size());
  SpectralCase out;
  for (std::size_t j = 0; j < g.nrings(); ++j)
    for (std::size_t i = 0; i < g.nlon; ++i) {
      const double lat = g.latitude[j], lon = g.longitude(i);
      const Vec3 X = a * Vec3(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
      const Vec3 e(-std::sin(lon), std::cos(lon), 0.0);
      const Vec3 n(-std::sin(lat) * std::cos(lon), -std::sin(lat) * std::sin(lon), std::cos(lat));
      const Vec3 wind = velocity(X);
      const std::size_t k = g.index(j, i);
      east[k] = wind.dot(e);
      north[k] = wind.dot(n);
      geopotential[k] = earth::gravity * depth(X);
      surface[k] = earth::gravity * c.topography(X);
      out.max_wind_speed = std::max(out.max_wind_speed, wind.norm());
      out.max_geopotential = std::max(out.max_geopotential, geopotential[k]);
    }
  const Truncation& t = transform.truncation();
  out.state = ModelState::zeros(t);
  out.surface_geopotential = t.zeros();
  transform.analyse_divergence_curl(east, north, out.state.divergence, out.state.vorticity);
  transform.analyse(geopotential, out.state.geopotential);
  transform.analyse(surface, out.surface_geopotential);
  return out;
}

} // namespace

SpectralCase initial_state(const Case& c, const HarmonicTransform& transform) {
  return analysed_state(c, transform, [&](const Vec3& X) { return c.depth(X); },
                        [&](const Vec3& X) { return c.velocity(X); });
}

SpectralCase exact_state(const Case& c, const HarmonicTransform& transform, double t) {
  return analysed_state(c, transform, [&](const Vec3& X) { return c.exact_depth(t, X); },
                        [&](const Vec3& X) { return c.exact_velocity(t, X); });
}

} // namespace sphsw::spectral
