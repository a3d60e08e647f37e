// Neighbour search: points filed into the cells of the auxiliary spherical
// grid (cell_grid.hpp); a query visits the cells overlapping its cap and
// tests the candidates on the central angle (by the chord).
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
  // The angle test on the squared chord, |q - p|^2 <= (2 sin(rho/2))^2: the
  // chord comes from coordinate differences, exact to an ulp however close
  // the points, and needs no transcendental function per candidate.
  const double chord_rho = 2.0 * std::sin(0.5 * rho), chord2_rho = chord_rho * chord_rho;
  cells_.for_each_cell_in_cap(q, rho, [&](std::size_t cell) {
    for (std::size_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
      const double dot = q.x() * px_[k] + q.y() * py_[k] + q.z() * pz_[k];
      // Coarse test on the dot product with slack first.
      if (dot < cos_rho - 1e-12) continue;
      const double dx = q.x() - px_[k], dy = q.y() - py_[k], dz = q.z() - pz_[k];
      if (dx * dx + dy * dy + dz * dz <= chord2_rho) f(static_cast<std::size_t>(members_[k]));
    }
  });
}

} // namespace sphsw
