// Neighbour search: points filed into the cells of the auxiliary spherical
// grid (cell_grid.hpp); a query visits the cells overlapping its cap and
// tests the candidates on the central angle (by the chord).
#pragma once

#include "solver/neighbours/cell_grid.hpp"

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

  // The same points with their offsets from the query, appended to the
  // caller's arrays: index[t] a point and (dx, dy, dz)[t] = point index[t]
  // minus the query, for t from 'count' on; returns the new count. The
  // arrays grow as needed and are never shrunk (their size is capacity, the
  // count says what is filled), so that a query after the first allocates
  // and clears nothing; the points are written where they are tested.
  std::size_t append_within(const Vec3& unit_query, double rho, std::vector<std::uint32_t>& index,
                            std::vector<double>& dx, std::vector<double>& dy, std::vector<double>& dz,
                            std::size_t count) const;

  const SphericalCellGrid& cells() const { return cells_; }
  std::size_t cell_of(const Vec3& unit_point) const { return cells_.cell_of(unit_point); }
  std::size_t cell_count() const { return cells_.cell_count(); }

private:
  void build(const double* x, const double* y, const double* z, std::size_t n);
  // The one cell walk and chord test of both visits. Per run of at most
  // 'chunk' candidates, out.space(m) gives arrays with room for m points
  // (j, and with 'Offsets' dx, dy, dz) and out.commit(n) takes the n that
  // passed, written at their front in the cell's order.
  template <bool Offsets, class Out> void visit_chunks(const Vec3& unit_query, double rho, Out& out) const;
  static constexpr std::size_t chunk = 64;
  // What out.space() gives.
  struct Space {
    std::uint32_t* j;
    double *dx, *dy, *dz;
  };

  SphericalCellGrid cells_;
  double cell_angle_, chord_cell_angle_; // the usual query's angle and its chord, 2 sin(angle / 2)
  std::vector<std::size_t> cell_start_; // CSR over cells
  std::vector<std::uint32_t> members_;  // point indices, grouped by cell
  std::vector<double> px_, py_, pz_;    // copies of the points, grouped by cell
};

template <bool Offsets, class Out> void NeighbourGrid::visit_chunks(const Vec3& q, double rho, Out& out) const {
  // The angle test on the squared chord, |p - q|^2 <= (2 sin(rho/2))^2: the
  // chord comes from coordinate differences, exact to an ulp however close
  // the points, and needs no transcendental function per candidate.
  const double chord_rho = rho == cell_angle_ ? chord_cell_angle_ : 2.0 * std::sin(0.5 * rho);
  const double chord2_rho = chord_rho * chord_rho;
  const double qx = q.x(), qy = q.y(), qz = q.z();
  // A cell's candidates are tested in chunks without a branch (a third or
  // so pass: a branch per candidate would be mispredicted about as often),
  // the passing ones compacted in the cell's order.
  cells_.for_each_cell_in_cap(q, rho, [&](std::size_t cell) {
    for (std::size_t k0 = cell_start_[cell]; k0 < cell_start_[cell + 1]; k0 += chunk) {
      const std::size_t k1 = std::min(k0 + chunk, cell_start_[cell + 1]);
      const auto space = out.space(k1 - k0);
      std::uint32_t* const passed = space.j;
      double *const dx = space.dx, *const dy = space.dy, *const dz = space.dz;
      std::size_t n = 0;
      for (std::size_t k = k0; k < k1; ++k) {
        const double x = px_[k] - qx, y = py_[k] - qy, z = pz_[k] - qz;
        passed[n] = members_[k];
        if constexpr (Offsets) dx[n] = x, dy[n] = y, dz[n] = z;
        n += x * x + y * y + z * z <= chord2_rho;
      }
      out.commit(n);
    }
  });
}

template <class F> void NeighbourGrid::for_each_within(const Vec3& q, double rho, F&& f) const {
  // Without the offsets: the neighbour lists' search does not read them.
  struct ToVisitor {
    F& f;
    std::uint32_t passed[chunk];
    Space space(std::size_t) { return {passed, nullptr, nullptr, nullptr}; }
    void commit(std::size_t n) {
      for (std::size_t t = 0; t < n; ++t) f(static_cast<std::size_t>(passed[t]));
    }
  } out{f, {}};
  visit_chunks<false>(q, rho, out);
}

inline std::size_t NeighbourGrid::append_within(const Vec3& q, double rho, std::vector<std::uint32_t>& index,
                                                std::vector<double>& dx, std::vector<double>& dy,
                                                std::vector<double>& dz, std::size_t count) const {
  struct ToArrays {
    std::vector<std::uint32_t>& index;
    std::vector<double>&dx, &dy, &dz;
    std::size_t count;
    Space space(std::size_t m) {
      if (index.size() < count + m) {
        const std::size_t size = 2 * (count + m);
        index.resize(size);
        dx.resize(size), dy.resize(size), dz.resize(size);
      }
      return {index.data() + count, dx.data() + count, dy.data() + count, dz.data() + count};
    }
    void commit(std::size_t n) { count += n; }
  } out{index, dx, dy, dz, count};
  visit_chunks<true>(q, rho, out);
  return out.count;
}

} // namespace sphsw
