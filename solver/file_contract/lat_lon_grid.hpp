// The common output grid of docs/user/file_contract.md: 1-degree, cell-centred,
// lat = -89.5..89.5, lon = 0.5..359.5, with exact spherical cell areas.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

namespace sphsw::format {

struct LatLonGrid {
  std::vector<double> lat_deg;   // cell centres, south to north
  std::vector<double> lon_deg;   // cell centres, east from 0
  std::vector<double> lat_bounds_deg; // nlat + 1 edges
  std::vector<double> lon_bounds_deg; // nlon + 1 edges
  std::vector<double> row_area;  // exact area of one cell in each row [m^2]

  std::size_t nlat() const { return lat_deg.size(); }
  std::size_t nlon() const { return lon_deg.size(); }
  std::size_t size() const { return nlat() * nlon(); }
  std::size_t index(std::size_t ilat, std::size_t ilon) const { return ilat * nlon() + ilon; }

  // Cell centre as a point on the sphere of the given radius.
  Eigen::Vector3d position(std::size_t ilat, std::size_t ilon, double radius) const;
  // Local unit vectors (zonal east, meridional north) at a cell centre.
  Eigen::Vector3d east(std::size_t ilat, std::size_t ilon) const;
  Eigen::Vector3d north(std::size_t ilat, std::size_t ilon) const;

  // Cells of 'degrees' size; 180/degrees and 360/degrees must be integers.
  static LatLonGrid regular(double degrees, double radius);
  static LatLonGrid one_degree(double radius) { return regular(1.0, radius); }
};

} // namespace sphsw::format
