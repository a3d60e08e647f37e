// Neighbour search: points filed into the cells of the auxiliary spherical
// grid (cell_grid.hpp); a query visits the cells overlapping its cap and
// tests the candidates on the exact central angle.
#pragma once

#include "solver/cell_grid.hpp"

#include <cstdint>

namespace sphsw {

class NeighbourGrid {
public:
  // unit_points: unit vectors; cell_angle: the smallest search radius the
  // grid is tuned for [rad] (larger queries stay correct, only slower).
  NeighbourGrid(const std::vector<Vec3>& unit_points, double cell_angle);
  // Same, from separate coordinate arrays (x, y, z of unit vectors).
  NeighbourGrid(const double* x, const double* y, const double* z, std::size_t n, double cell_angle);

  // Calls f(j) for every point j with central angle to 'unit_query' <= rho.
  template <class F> void for_each_within(const Vec3& unit_query, double rho, F&& f) const;

  const SphericalCellGrid& cells() const { return cells_; }
  std::size_t cell_of(const Vec3& unit_point) const { return cells_.cell_of(unit_point); }
  std::size_t cell_count() const { return cells_.cell_count(); }

private:
  void build(const double* x, const double* y, const double* z, std::size_t n);

  SphericalCellGrid cells_;
  std::vector<std::size_t> cell_start_; // CSR over cells
  std::vector<std::uint32_t> members_;  // point indices, grouped by cell
  std::vector<double> px_, py_, pz_;    // copies of the points, grouped by cell
};

template <class F> void NeighbourGrid::for_each_within(const Vec3& q, double rho, F&& f) const {
  const double cos_rho = std::cos(rho);
  cells_.for_each_cell_in_cap(q, rho, [&](std::size_t cell) {
    for (std::size_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
      const double dot = q.x() * px_[k] + q.y() * py_[k] + q.z() * pz_[k];
      // Coarse test on the dot product with slack, then the exact angle:
      // near rho the dot product is not precise enough on its own.
      if (dot < cos_rho - 1e-12) continue;
      const Vec3 p(px_[k], py_[k], pz_[k]);
      if (std::atan2(q.cross(p).norm(), q.dot(p)) <= rho) f(static_cast<std::size_t>(members_[k]));
    }
  });
}

} // namespace sphsw
