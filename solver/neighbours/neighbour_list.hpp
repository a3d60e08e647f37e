// Verlet neighbour lists: for each owned particle, every particle within the
// kernel support plus a skin, so a list stays valid until some particle has
// moved half the skin. Each list is sorted by global id, which makes every
// pair sum independent of the particles' storage order (and so, later, of
// the domain decomposition).
#pragma once

#include "solver/particles/particle_arrays.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

namespace sphsw {

class NeighbourList {
public:
  // Lists neighbours within support * (1 + skin) of each owned particle.
  // With 'remember', a build for exactly the configuration of the last
  // remembered one (the same ids at the same positions, bit for bit, the
  // same owned count and search radius) restores that list instead of
  // searching, and any other build is remembered: after every remap the
  // particles sit on the same reference set in the same order, so the
  // search is done once per run instead of once per remap.
  void build(const Particles& p, double support, double skin, double radius, bool remember = false);

  // The pairs of 'wider' (a list of the same particles, built with a larger
  // skin) within the chord 2 sin(support / 2a) + skin support / a of each
  // other at p's positions, in wider's order: a subsequence of its lists, so
  // a pair pass over this list finds the same pairs in the same order. This
  // list then holds every pair within the support until a particle has
  // moved half the skin (needs_rebuild()), by the triangle inequality of
  // chords, provided wider held every pair within this reach at p's
  // positions: a caller's condition (Simulation::refresh_near_list()).
  void build_within(const NeighbourList& wider, const Particles& p, double support, double skin, double radius);
  // That reach, on the unit sphere: build_within()'s test, and what a caller
  // compares with the wider list's search chord.
  static double within_chord(double support, double skin, double radius) {
    return 2.0 * std::sin(0.5 * support / radius) + skin * support / radius;
  }
  // The widest skin a near list built from a list of skin 'wide_skin' may
  // have once the particles have moved up to 'moved' [m] since the list's
  // build (negative: none). The list holds every pair whose chord was
  // within wider = 2 sin((1 + wide_skin) S / 2a) at its build (the search's
  // test); each pair within within_chord(S, s, a) now was within that plus
  // 2 moved / a then (the triangle inequality of chords), so the list has
  // them all if that is <= wider. The near list then serves while no
  // particle moves more than s S / 2 (needs_rebuild()). 0.1 % of margin on
  // the motion, as moved_beyond() has.
  static double near_skin_within(double support, double wide_skin, double radius, double moved) {
    const double wider = 2.0 * std::sin(0.5 * support * (1 + wide_skin) / radius);
    return (wider - within_chord(support, 0.0, radius) - 2.0 * 1.001 * moved / radius) * radius / support;
  }

  // Whether the particles moved far enough since build() to invalidate it.
  bool needs_rebuild(const Particles& p) const;
  // Whether an owned particle moved more than 'distance' [m] since build()
  // (with needs_rebuild()'s margin: a little less counts).
  bool moved_beyond(const Particles& p, double distance) const;
  // The largest chord [m] an owned particle moved since build().
  double largest_move(const Particles& p) const;

  // Nonzero when the last build() was a remembering one: the same number
  // for every build at one remembered configuration (restored or first
  // remembered), a new one whenever another configuration is remembered.
  // With at_build_positions(), what a caller keying its own per-pair
  // results by the configuration needs (Simulation's reference-set pairs).
  std::uint64_t remembered_configuration() const { return configuration_; }
  // Whether every particle is still exactly where it was at build().
  bool at_build_positions(const Particles& p) const;

  std::size_t owned() const { return start.empty() ? 0 : start.size() - 1; }
  std::size_t pairs() const { return index.size(); }

  std::vector<std::size_t> start;    // CSR offsets, owned + 1
  std::vector<std::uint32_t> index;  // neighbour j (excludes i itself)

private:
  // The largest squared chord [m^2] an owned particle moved since build().
  double largest_move_squared(const Particles& p) const;
  void search(const Particles& p, double support, double skin, double radius);
  // What needs_rebuild(), moved_beyond() and at_build_positions() compare
  // with, for build() and build_within() alike.
  void record_build(const Particles& p, double support, double skin, double radius, std::uint64_t configuration);

  std::vector<double> x0_, y0_, z0_; // positions at build time
  double allowed_ = 0;               // half the skin [m]
  double radius_ = 1;
  std::uint64_t configuration_ = 0, configurations_ = 0; // remembered_configuration(), and how many so far

  // The remembered configuration and its list.
  struct Remembered {
    std::vector<std::int64_t> id;
    std::vector<double> x, y, z;
    std::size_t owned = 0;
    double support = 0, skin = 0, radius = 0;
    std::vector<std::size_t> start;
    std::vector<std::uint32_t> index;
  } remembered_;
};

} // namespace sphsw
