#include "solver/neighbours/neighbour_list.hpp"

#include "solver/neighbours/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sphsw {

void NeighbourList::build(const Particles& p, double support, double skin, double radius, bool remember) {
  Remembered& r = remembered_;
  const bool same = remember && r.owned == p.owned && r.support == support && r.skin == skin &&
                    r.radius == radius && r.id == p.id && r.x == p.x && r.y == p.y && r.z == p.z;
  if (same) {
    start = r.start;
    index = r.index;
  } else {
    search(p, support, skin, radius);
    if (remember) {
      ++configurations_;
      r.id = p.id;
      r.x = p.x;
      r.y = p.y;
      r.z = p.z;
      r.owned = p.owned;
      r.support = support;
      r.skin = skin;
      r.radius = radius;
      r.start = start;
      r.index = index;
    }
  }
  record_build(p, support, skin, radius, remember ? configurations_ : 0);
}

void NeighbourList::record_build(const Particles& p, double support, double skin, double radius,
                                 std::uint64_t configuration) {
  configuration_ = configuration;
  x0_.assign(p.x.begin(), p.x.end());
  y0_.assign(p.y.begin(), p.y.end());
  z0_.assign(p.z.begin(), p.z.end());
  allowed_ = 0.5 * skin * support;
  radius_ = radius;
}

void NeighbourList::search(const Particles& p, double support, double skin, double radius) {
  const std::size_t n = p.size();
  std::vector<double> ux(n), uy(n), uz(n);
  for (std::size_t i = 0; i < n; ++i) {
    ux[i] = p.x[i] / radius;
    uy[i] = p.y[i] / radius;
    uz[i] = p.z[i] / radius;
  }
  const double rho = support * (1 + skin) / radius;
  const NeighbourGrid grid(ux.data(), uy.data(), uz.data(), n, rho);
  // Each list sorted by global id, without a sort per particle (sorting
  // ~47 neighbours each was half of the search): the relation is symmetric
  // (the same chord test either way, to the bit), so every particle j,
  // taken in id order, is appended to the list of every owned i it finds.
  // The lists then fill in id order: one sort of the particles by id, and
  // a stable counting sort of the pairs by i.
  std::vector<std::uint64_t> by_id(n);
  for (std::size_t j = 0; j < n; ++j)
    by_id[j] = static_cast<std::uint64_t>(p.id[j]) << 32 | static_cast<std::uint64_t>(j); // ids, indices < 2^32
  std::sort(by_id.begin(), by_id.end());
  // found[found_start[t] .. found_start[t + 1]) are the owned i that the
  // t-th particle in id order finds (4 bytes a pair: the one temporary).
  std::vector<std::uint32_t> found;
  std::vector<std::size_t> found_start(n + 1, 0);
  found.reserve(p.owned * 48);
  for (std::size_t t = 0; t < n; ++t) {
    const std::size_t j = static_cast<std::size_t>(by_id[t] & 0xffffffffu);
    grid.for_each_within(Vec3(ux[j], uy[j], uz[j]), rho, [&](std::size_t i) {
      if (i < p.owned && i != j) found.push_back(static_cast<std::uint32_t>(i));
    });
    found_start[t + 1] = found.size();
  }
  start.assign(p.owned + 1, 0);
  for (const std::uint32_t i : found) ++start[i + 1];
  for (std::size_t i = 0; i < p.owned; ++i) start[i + 1] += start[i];
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  index.resize(found.size());
  for (std::size_t t = 0; t < n; ++t) {
    const std::uint32_t j = static_cast<std::uint32_t>(by_id[t] & 0xffffffffu);
    for (std::size_t k = found_start[t]; k < found_start[t + 1]; ++k) index[fill[found[k]]++] = j;
  }
}

bool NeighbourList::at_build_positions(const Particles& p) const {
  return p.x == x0_ && p.y == y0_ && p.z == z0_;
}

void NeighbourList::build_within(const NeighbourList& wider, const Particles& p, double support, double skin,
                                 double radius) {
  const double inv_a = 1.0 / radius;
  const double reach = within_chord(support, skin, radius);
  const double reach2 = reach * reach;
  start.assign(p.owned + 1, 0);
  index.clear();
  for (std::size_t i = 0; i < p.owned; ++i) {
    const double xi = p.x[i] * inv_a, yi = p.y[i] * inv_a, zi = p.z[i] * inv_a;
    for (std::size_t k = wider.start[i]; k < wider.start[i + 1]; ++k) {
      const std::uint32_t j = wider.index[k];
      const double dx = xi - p.x[j] * inv_a, dy = yi - p.y[j] * inv_a, dz = zi - p.z[j] * inv_a;
      if (dx * dx + dy * dy + dz * dz <= reach2) index.push_back(j);
    }
    start[i + 1] = index.size();
  }
  record_build(p, support, skin, radius, 0);
}

bool NeighbourList::needs_rebuild(const Particles& p) const { return moved_beyond(p, allowed_); }

bool NeighbourList::moved_beyond(const Particles& p, double distance) const {
  if (x0_.size() != p.size()) return true;
  // Chord length bounds the arc from below, and the arc/chord ratio is 1 to
  // 1e-4 at these displacements; compare squared chords against the allowance
  // with that ratio folded in.
  return largest_move_squared(p) > distance * distance * (1 - 1e-3);
}

double NeighbourList::largest_move_squared(const Particles& p) const {
  // Owned particles only: each rank answers for its own (ghosts are another
  // rank's owned particles), and the ranks decide together.
  double largest2 = 0;
  for (std::size_t i = 0; i < p.owned; ++i) {
    const double dx = p.x[i] - x0_[i], dy = p.y[i] - y0_[i], dz = p.z[i] - z0_[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    largest2 = d2 > largest2 ? d2 : largest2;
  }
  return largest2;
}

double NeighbourList::largest_move(const Particles& p) const {
  if (x0_.size() != p.size()) throw std::logic_error("NeighbourList::largest_move: the particles are not the list's");
  return std::sqrt(largest_move_squared(p));
}

} // namespace sphsw
