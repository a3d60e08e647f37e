#include "solver/neighbour_list.hpp"

#include "solver/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>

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
  start.assign(p.owned + 1, 0);
  index.clear();
  index.reserve(p.owned * 40);
  // Sorted by global id through keys id * 2^32 + j: ids are unique, so the
  // order is the id order, and sorting plain integers needs no indirection
  // (ids and indices stay below 2^32: at most 1e9 particles).
  std::vector<std::uint64_t> found;
  for (std::size_t i = 0; i < p.owned; ++i) {
    found.clear();
    grid.for_each_within(Vec3(ux[i], uy[i], uz[i]), rho, [&](std::size_t j) {
      if (j != i) found.push_back(static_cast<std::uint64_t>(p.id[j]) << 32 | static_cast<std::uint64_t>(j));
    });
    std::sort(found.begin(), found.end());
    for (const std::uint64_t key : found) index.push_back(static_cast<std::uint32_t>(key & 0xffffffffu));
    start[i + 1] = index.size();
  }
}

bool NeighbourList::needs_rebuild(const Particles& p) const {
  if (x0_.size() != p.size()) return true;
  // Chord length bounds the arc from below, and the arc/chord ratio is 1 to
  // 1e-4 at these displacements; compare squared chords against the allowance
  // with that ratio folded in.
  const double limit = allowed_ * allowed_ * (1 - 1e-3);
  // Owned particles only: each rank answers for its own (ghosts are another
  // rank's owned particles), and the ranks decide together.
  for (std::size_t i = 0; i < p.owned; ++i) {
    const double dx = p.x[i] - x0_[i], dy = p.y[i] - y0_[i], dz = p.z[i] - z0_[i];
    if (dx * dx + dy * dy + dz * dz > limit) return true;
  }
  return false;
}

} // namespace sphsw
