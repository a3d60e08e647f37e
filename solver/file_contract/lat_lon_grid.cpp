#include "solver/file_contract/lat_lon_grid.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace sphsw::format {

namespace {
double radians(double deg) { return deg * std::numbers::pi / 180.0; }
} // namespace

LatLonGrid LatLonGrid::regular(double degrees, double radius) {
  const double nlat_d = 180.0 / degrees, nlon_d = 360.0 / degrees;
  const auto nlat = static_cast<std::size_t>(std::lround(nlat_d));
  const auto nlon = static_cast<std::size_t>(std::lround(nlon_d));
  if (degrees <= 0 || std::abs(nlat_d - nlat) > 1e-9 || std::abs(nlon_d - nlon) > 1e-9)
    throw std::invalid_argument("grid spacing must divide 180 degrees");
  LatLonGrid g;
  for (std::size_t j = 0; j <= nlat; ++j) g.lat_bounds_deg.push_back(-90.0 + degrees * j);
  for (std::size_t i = 0; i <= nlon; ++i) g.lon_bounds_deg.push_back(degrees * i);
  for (std::size_t j = 0; j < nlat; ++j) {
    g.lat_deg.push_back(-90.0 + degrees * (j + 0.5));
    // Exact area of a lat-lon cell: a^2 dlon (sin th_north - sin th_south).
    g.row_area.push_back(radius * radius * radians(degrees) *
                         (std::sin(radians(g.lat_bounds_deg[j + 1])) -
                          std::sin(radians(g.lat_bounds_deg[j]))));
  }
  for (std::size_t i = 0; i < nlon; ++i) g.lon_deg.push_back(degrees * (i + 0.5));
  return g;
}

Eigen::Vector3d LatLonGrid::position(std::size_t ilat, std::size_t ilon, double radius) const {
  const double th = radians(lat_deg[ilat]), la = radians(lon_deg[ilon]);
  return radius * Eigen::Vector3d(std::cos(th) * std::cos(la), std::cos(th) * std::sin(la), std::sin(th));
}

Eigen::Vector3d LatLonGrid::east(std::size_t, std::size_t ilon) const {
  const double la = radians(lon_deg[ilon]);
  return {-std::sin(la), std::cos(la), 0.0};
}

Eigen::Vector3d LatLonGrid::north(std::size_t ilat, std::size_t ilon) const {
  const double th = radians(lat_deg[ilat]), la = radians(lon_deg[ilon]);
  return {-std::sin(th) * std::cos(la), -std::sin(th) * std::sin(la), std::cos(th)};
}

} // namespace sphsw::format
