#include "solver/neighbours/neighbour_grid.hpp"

namespace sphsw {

NeighbourGrid::NeighbourGrid(const std::vector<Vec3>& points, double cell_angle)
    : cells_(cell_angle), cell_angle_(cell_angle), chord_cell_angle_(2.0 * std::sin(0.5 * cell_angle)) {
  std::vector<double> x(points.size()), y(points.size()), z(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    x[i] = points[i].x();
    y[i] = points[i].y();
    z[i] = points[i].z();
  }
  build(x.data(), y.data(), z.data(), points.size());
}

NeighbourGrid::NeighbourGrid(const double* x, const double* y, const double* z, std::size_t n, double cell_angle)
    : cells_(cell_angle), cell_angle_(cell_angle), chord_cell_angle_(2.0 * std::sin(0.5 * cell_angle)) {
  build(x, y, z, n);
}

void NeighbourGrid::build(const double* x, const double* y, const double* z, std::size_t n) {
  const std::size_t cells = cells_.cell_count();
  std::vector<std::size_t> cell(n);
  cell_start_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = cells_.cell_of(Vec3(x[i], y[i], z[i]));
    ++cell_start_[cell[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  std::vector<std::size_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  members_.resize(n);
  px_.resize(n);
  py_.resize(n);
  pz_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = fill[cell[i]]++;
    members_[k] = static_cast<std::uint32_t>(i);
    px_[k] = x[i];
    py_[k] = y[i];
    pz_[k] = z[i];
  }
}

} // namespace sphsw
