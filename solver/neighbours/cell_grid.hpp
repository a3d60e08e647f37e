// The auxiliary spherical grid of longitude-latitude cells (the seed paper's
// design, modified at the poles). It serves twice: the neighbour search
// files particles into its cells, and the domain decomposition hands its
// cells to ranks.
//
// Latitude bands are at least one cell angle tall; each band has as many
// longitude cells as fit at its central latitude, down to a single cell in
// the polar bands, so that every cell is about cell_angle wide in arc (a
// plain lon-lat grid would have slivers at the poles). The cells overlapping
// the spherical cap of angular radius rho around (lon_c, lat_c) are those of
// the bands overlapping [lat_c - rho, lat_c + rho] within lon_c +- dlon,
// sin(dlon) = sin(rho) / cos(lat_c), the exact longitude half-width of the
// cap; a cap that contains a pole takes whole bands. That keeps every search
// exact at and near both poles and across the 0/2pi seam.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

namespace sphsw {

using Vec3 = Eigen::Vector3d;

class SphericalCellGrid {
public:
  explicit SphericalCellGrid(double cell_angle);

  std::size_t cell_count() const { return band_first_.back(); }
  // Cell of a unit vector, in band-major order.
  std::size_t cell_of(const Vec3& unit_point) const;
  // Unit vector at the centre of a cell (band and longitude midpoints; the
  // pole for a polar cap).
  Vec3 cell_centre(std::size_t cell) const;
  // Largest central angle from the centre to a point of the cell [rad].
  double cell_radius(std::size_t cell) const;
  // Calls f(cell) once for every cell that may hold a point within central
  // angle rho of 'unit_query' (a superset: the cap's lat-lon bounding box).
  template <class F> void for_each_cell_in_cap(const Vec3& unit_query, double rho, F&& f) const;

private:
  int band_of(std::size_t cell) const;
  // A small margin on the cap so round-off in the band edges never drops a
  // candidate; callers test candidates on the exact central angle.
  static constexpr double cap_margin = 1e-9;
  double cell_angle_ = 0, sin_cell_angle_ = 0; // sin(cell_angle + cap_margin)
  int bands_ = 1;
  double band_height_ = 0;
  std::vector<int> band_cells_;         // longitude cells per band
  std::vector<std::size_t> band_first_; // first cell of each band, bands + 1
};

template <class F> void SphericalCellGrid::for_each_cell_in_cap(const Vec3& q, double rho, F&& f) const {
  constexpr double pi = std::numbers::pi, two_pi = 2 * std::numbers::pi;
  const double margin = cap_margin;
  const double lat = std::asin(std::clamp(q.z(), -1.0, 1.0));
  double lon = std::atan2(q.y(), q.x());
  if (lon < 0) lon += two_pi;
  const double r = rho + margin;
  // sin(r) for the grid's own angle, the usual query, computed once.
  const double sin_r = rho == cell_angle_ ? sin_cell_angle_ : std::sin(r);
  const int b0 = std::max(0, static_cast<int>(std::floor((lat - r + pi / 2) / band_height_)));
  const int b1 = std::min(bands_ - 1, static_cast<int>(std::floor((lat + r + pi / 2) / band_height_)));
  const bool contains_pole = std::abs(lat) + r >= pi / 2;
  double half_width = pi;
  if (!contains_pole) half_width = std::asin(std::min(1.0, sin_r / std::cos(lat)));
  for (int b = b0; b <= b1; ++b) {
    const int nc = band_cells_[b];
    const std::size_t first = band_first_[b];
    if (half_width >= pi || nc == 1) {
      for (int c = 0; c < nc; ++c) f(first + c);
      continue;
    }
    const double w = two_pi / nc;
    const long c0 = static_cast<long>(std::floor((lon - half_width) / w));
    const long c1 = static_cast<long>(std::floor((lon + half_width) / w));
    const long count = std::min<long>(nc, c1 - c0 + 1);
    for (long k = 0; k < count; ++k) {
      long c = (c0 + k) % nc;
      if (c < 0) c += nc;
      f(first + static_cast<std::size_t>(c));
    }
  }
}

} // namespace sphsw
