#include "reference/spectral/ring_grid.hpp"

#include <sharp_geomhelpers.h>

#include <numbers>
#include <stdexcept>

namespace sphsw::spectral {

double RingGrid::longitude(std::size_t ilon) const {
  return first_longitude + 2 * std::numbers::pi * static_cast<double>(ilon) / static_cast<double>(nlon);
}

RingGrid RingGrid::gaussian(std::size_t nlat, std::size_t nlon) {
  // libsharp computes the Gauss-Legendre nodes and weights (to round-off at
  // any size); read them back so that the model and libsharp use the same.
  sharp_geom_info* info = nullptr;
  sharp_make_gauss_geom_info(static_cast<int>(nlat), static_cast<int>(nlon), 0.0, 1, static_cast<int>(nlon), &info);
  RingGrid g;
  g.nlon = nlon;
  g.latitude.assign(nlat, 0.0);
  std::vector<double> ring_weight(nlat, 0.0);
  for (int p = 0; p < info->npairs; ++p)
    for (const sharp_ringinfo* r : {&info->pair[p].r1, &info->pair[p].r2}) {
      if (r->nph <= 0) continue;
      const auto ring = static_cast<std::size_t>(r->ofs) / nlon;
      g.latitude[ring] = std::numbers::pi / 2 - r->theta;
      ring_weight[ring] = r->weight; // Gauss weight times 2 pi / nlon
    }
  sharp_destroy_geom_info(info);
  g.weight.resize(g.size());
  for (std::size_t j = 0; j < nlat; ++j)
    for (std::size_t i = 0; i < nlon; ++i) g.weight[g.index(j, i)] = ring_weight[j];
  return g;
}

RingGrid RingGrid::cell_centres(const format::LatLonGrid& grid) {
  RingGrid g;
  g.nlon = grid.nlon();
  g.first_longitude = grid.lon_deg.front() * std::numbers::pi / 180.0;
  for (double lat : grid.lat_deg) g.latitude.push_back(lat * std::numbers::pi / 180.0);
  // A regular grid: its longitudes must be equally spaced from the first.
  for (std::size_t i = 0; i < g.nlon; ++i)
    if (std::abs(grid.lon_deg[i] * std::numbers::pi / 180.0 - g.longitude(i)) > 1e-12)
      throw std::invalid_argument("output grid longitudes are not equally spaced over 360 degrees");
  return g;
}

namespace {
bool has_small_prime_factors_only(std::size_t n) {
  for (std::size_t p : {2u, 3u, 5u})
    while (n % p == 0) n /= p;
  return n == 1;
}
} // namespace

RingGrid RingGrid::alias_free_gaussian(int T) {
  std::size_t nlon = 3 * static_cast<std::size_t>(T) + 1;
  while (nlon % 2 != 0 || !has_small_prime_factors_only(nlon)) ++nlon;
  return gaussian(nlon / 2, nlon);
}

} // namespace sphsw::spectral
