#include "solver/neighbours/cell_grid.hpp"

#include <stdexcept>

namespace sphsw {

SphericalCellGrid::SphericalCellGrid(double cell_angle) {
  constexpr double pi = std::numbers::pi;
  if (!(cell_angle > 0)) throw std::invalid_argument("cell grid: the cell angle must be positive");
  cell_angle_ = cell_angle;
  sin_cell_angle_ = std::sin(cell_angle + cap_margin);
  bands_ = std::max(1, static_cast<int>(std::floor(pi / cell_angle)));
  band_height_ = pi / bands_;
  band_cells_.resize(bands_);
  band_first_.resize(bands_ + 1);
  band_first_[0] = 0;
  for (int b = 0; b < bands_; ++b) {
    const double lat_mid = -pi / 2 + (b + 0.5) * band_height_;
    band_cells_[b] = std::max(1, static_cast<int>(std::floor(2 * pi * std::cos(lat_mid) / cell_angle)));
    band_first_[b + 1] = band_first_[b] + band_cells_[b];
  }
}

std::size_t SphericalCellGrid::cell_of(const Vec3& p) const {
  constexpr double pi = std::numbers::pi;
  const double lat = std::asin(std::clamp(p.z(), -1.0, 1.0));
  double lon = std::atan2(p.y(), p.x());
  if (lon < 0) lon += 2 * pi;
  const int b = std::clamp(static_cast<int>(std::floor((lat + pi / 2) / band_height_)), 0, bands_ - 1);
  const int nc = band_cells_[b];
  const int c = std::clamp(static_cast<int>(std::floor(lon / (2 * pi) * nc)), 0, nc - 1);
  return band_first_[b] + static_cast<std::size_t>(c);
}

int SphericalCellGrid::band_of(std::size_t cell) const {
  const auto it = std::upper_bound(band_first_.begin(), band_first_.end(), cell);
  return static_cast<int>(it - band_first_.begin()) - 1;
}

double SphericalCellGrid::cell_radius(std::size_t cell) const {
  constexpr double pi = std::numbers::pi;
  const int b = band_of(cell);
  const bool polar = b == 0 || b == bands_ - 1;
  if (band_cells_[b] == 1) return polar ? band_height_ : pi; // a cap; a whole ring (never near the centre)
  // The farthest point of a lat-lon rectangle from its centre is a corner:
  // along each edge the distance grows monotonically away from the midpoint.
  const Vec3 c = cell_centre(cell);
  const double lat0 = -pi / 2 + b * band_height_, lat1 = lat0 + band_height_;
  const double w = 2 * pi / band_cells_[b];
  const double lon0 = static_cast<double>(cell - band_first_[b]) * w, lon1 = lon0 + w;
  double r = 0;
  for (double lat : {lat0, lat1})
    for (double lon : {lon0, lon1}) {
      const Vec3 q(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
      r = std::max(r, std::atan2(c.cross(q).norm(), c.dot(q)));
    }
  return r;
}

Vec3 SphericalCellGrid::cell_centre(std::size_t cell) const {
  constexpr double pi = std::numbers::pi;
  const int b = band_of(cell);
  if (band_cells_[b] == 1 && (b == 0 || b == bands_ - 1)) return {0.0, 0.0, b == 0 ? -1.0 : 1.0}; // polar cap
  const double lat = -pi / 2 + (b + 0.5) * band_height_;
  const double lon = (static_cast<double>(cell - band_first_[b]) + 0.5) * 2 * pi / band_cells_[b];
  return {std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
}

} // namespace sphsw
