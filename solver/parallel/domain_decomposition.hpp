// The domain decomposition: the cells of the auxiliary spherical grid
// (cell_grid.hpp, the same grid that finds neighbours) are handed to ranks.
//
// The cells are put in order along a three-dimensional Hilbert curve through
// their centres, and the curve is cut into one contiguous run per rank with
// equal particle counts. A curve in 3D treats the sphere without
// coordinates, so the poles are not special: the runs are compact patches
// everywhere, where an ordering in longitude and latitude would give wedges
// that all meet at each pole (docs/design/parallel.md).
//
// Every rank computes the same decomposition from the same global cell
// counts, with integer arithmetic only, so no rank has to be told it.
#pragma once

#include "solver/neighbours/cell_grid.hpp"

#include <cstdint>
#include <vector>

namespace sphsw {

class DomainDecomposition {
public:
  // cell_angle: the angular size of the cells [rad], also the ghost depth;
  // ranks >= 1.
  DomainDecomposition(double cell_angle, int ranks);

  const SphericalCellGrid& cells() const { return cells_; }
  int ranks() const { return ranks_; }
  double halo_angle() const { return halo_angle_; }

  // Cuts the curve into runs of equal total weight (global particle counts
  // per cell, the same on every rank).
  void balance(const std::vector<std::int64_t>& weight_per_cell);
  // Whether every point within the ghost depth of every point of the cell
  // lies in cells of the same owner: its particles are nobody's ghosts.
  bool interior(std::size_t cell) const { return interior_[cell] != 0; }

  int owner_of_cell(std::size_t cell) const { return owner_[cell]; }
  int owner_of(const Vec3& unit_point) const { return owner_[cells_.cell_of(unit_point)]; }
  // Position of a cell along the curve (for ordering particles by locality).
  std::size_t curve_position(std::size_t cell) const { return curve_position_[cell]; }

private:
  SphericalCellGrid cells_;
  int ranks_;
  std::vector<std::size_t> curve_order_;    // cells in curve order
  std::vector<std::size_t> curve_position_; // inverse of curve_order_
  std::vector<int> owner_;
  std::vector<char> interior_;
  std::vector<double> cell_radius_;
  double halo_angle_;
};

// Index along a 3D Hilbert curve of a point of the cube [-1, 1]^3, with
// 'bits' bits per axis (at most 21).
std::uint64_t hilbert_index(const Vec3& point, int bits = 16);

} // namespace sphsw
