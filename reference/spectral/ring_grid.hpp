// A grid made of latitude rings of equally spaced longitudes: the Gaussian
// transform grid of the model and the 1-degree output grid of
// docs/user/file_contract.md both are one. Values are stored ring after ring
// (value index = ring offset + longitude index), in the ring order given.
#pragma once

#include "solver/file_contract/lat_lon_grid.hpp"

#include <cstddef>
#include <vector>

namespace sphsw::spectral {

struct RingGrid {
  std::size_t nlon = 0;
  double first_longitude = 0.0;        // [rad] of longitude index 0
  std::vector<double> latitude;        // [rad] per ring
  std::vector<double> weight;          // quadrature weight per point (area on the unit sphere); Gaussian only

  std::size_t nrings() const { return latitude.size(); }
  std::size_t size() const { return nrings() * nlon; }
  std::size_t index(std::size_t ring, std::size_t ilon) const { return ring * nlon + ilon; }
  double longitude(std::size_t ilon) const;

  // The Gauss-Legendre grid, rings north to south. Quadrature with its
  // weights is exact for polynomials of degree <= 2 nlat - 1 in sin(lat)
  // and trigonometric polynomials of degree < nlon in longitude.
  static RingGrid gaussian(std::size_t nlat, std::size_t nlon);

  // The cell centres of a LatLonGrid, rings south to north (the file order).
  static RingGrid cell_centres(const format::LatLonGrid& grid);

  // The alias-free transform grid of a triangular truncation T for
  // quadratic terms: nlon >= 3T + 1 with no prime factor above 5 (fast
  // FFTs), nlat = nlon / 2 >= (3T + 1) / 2.
  static RingGrid alias_free_gaussian(int T);
};

} // namespace sphsw::spectral
