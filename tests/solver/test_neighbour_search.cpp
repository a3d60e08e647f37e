// The neighbour grid against brute force, where lon-lat grids go wrong:
// uniform random sets, clusters at both poles, and sets across the 0/360 seam;
// the near list of a wider Verlet list.
#include "solver/neighbours/neighbour_grid.hpp"
#include "solver/neighbours/neighbour_list.hpp"
#include "solver/particles/particle_arrays.hpp"

#include <algorithm>
#include <gtest/gtest.h>
#include <numbers>
#include <random>

using namespace sphsw;

namespace {

constexpr double deg = std::numbers::pi / 180;

Vec3 from_lon_lat(double lon, double lat) {
  return {std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
}

std::vector<Vec3> uniform_set(std::size_t n, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  std::vector<Vec3> p;
  for (std::size_t i = 0; i < n; ++i) p.push_back(Vec3(g(rng), g(rng), g(rng)).normalized());
  return p;
}

// Points within 'radius' of the pole (sign +1 north, -1 south).
std::vector<Vec3> polar_cluster(std::size_t n, double radius, double sign, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> p;
  for (std::size_t i = 0; i < n; ++i) {
    const double colat = radius * std::sqrt(u(rng)), lon = 2 * std::numbers::pi * u(rng);
    p.push_back(from_lon_lat(lon, sign * (std::numbers::pi / 2 - colat)));
  }
  return p;
}

// Points with longitudes within 'width' of the seam at 0/360.
std::vector<Vec3> seam_set(std::size_t n, double width, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> lon(-width, width), lat(-80 * deg, 80 * deg);
  std::vector<Vec3> p;
  for (std::size_t i = 0; i < n; ++i) p.push_back(from_lon_lat(lon(rng), lat(rng)));
  return p;
}

void expect_matches_brute_force(const std::vector<Vec3>& points, const std::vector<Vec3>& queries, double rho) {
  const NeighbourGrid grid(points, rho);
  for (const Vec3& q : queries) {
    std::vector<std::size_t> found, expected;
    grid.for_each_within(q, rho, [&](std::size_t j) { found.push_back(j); });
    for (std::size_t j = 0; j < points.size(); ++j)
      if (std::atan2(q.cross(points[j]).norm(), q.dot(points[j])) <= rho) expected.push_back(j);
    std::sort(found.begin(), found.end());
    ASSERT_EQ(found, expected) << "query (" << q.transpose() << "), rho " << rho;
  }
}

} // namespace

TEST(NeighbourSearch, UniformRandomSetsMatchBruteForce) {
  std::mt19937_64 rng(11);
  for (double rho : {0.01, 0.05, 0.2, 1.0}) {
    const auto points = uniform_set(4000, rng);
    expect_matches_brute_force(points, uniform_set(300, rng), rho);
    expect_matches_brute_force(points, std::vector<Vec3>(points.begin(), points.begin() + 300), rho);
  }
}

TEST(NeighbourSearch, ClustersAtBothPolesMatchBruteForce) {
  std::mt19937_64 rng(12);
  for (double sign : {1.0, -1.0}) {
    auto points = polar_cluster(3000, 1 * deg, sign, rng);
    // Exactly on the pole, too.
    points.push_back(Vec3(0, 0, sign));
    auto queries = polar_cluster(200, 1.5 * deg, sign, rng);
    queries.push_back(Vec3(0, 0, sign));
    for (double rho : {0.1 * deg, 0.5 * deg, 1 * deg, 3 * deg}) expect_matches_brute_force(points, queries, rho);
  }
}

TEST(NeighbourSearch, SetsAcrossTheSeamMatchBruteForce) {
  std::mt19937_64 rng(13);
  const auto points = seam_set(3000, 2 * deg, rng);
  const auto queries = seam_set(300, 3 * deg, rng);
  for (double rho : {0.2 * deg, 1 * deg, 4 * deg}) expect_matches_brute_force(points, queries, rho);
}

TEST(NeighbourSearch, QueriesLargerThanTheCellSizeStayExact) {
  std::mt19937_64 rng(14);
  const auto points = uniform_set(2000, rng);
  const NeighbourGrid grid(points, 0.02);
  std::size_t found = 0;
  grid.for_each_within(Vec3(0, 0, 1), std::numbers::pi, [&](std::size_t) { ++found; });
  EXPECT_EQ(found, points.size()); // a cap of radius pi is the whole sphere
}

namespace {
// Particles at the unit vectors 'points' on the sphere of radius a, ids in
// order, all owned.
Particles at_points(const std::vector<Vec3>& points, double a) {
  Particles p;
  p.resize(points.size());
  p.owned = points.size();
  for (std::size_t i = 0; i < points.size(); ++i) {
    p.id[i] = static_cast<std::int64_t>(i);
    p.set_position(i, a * points[i]);
  }
  return p;
}

// Every particle moved by just under 'step' [m] (chord), tangentially in a
// random direction.
void move_all(Particles& p, double step, double a, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  for (std::size_t i = 0; i < p.owned; ++i) {
    const Vec3 x = p.position(i);
    Vec3 d(g(rng), g(rng), g(rng));
    d -= d.dot(x / a) * (x / a);
    Vec3 moved = a * (x + step * d.normalized()).normalized();
    while ((moved - x).norm() >= step) moved = a * (x + 0.9 * (moved - x)).normalized();
    p.set_position(i, moved);
  }
}

// Counts the pairs within the support (brute force) and fails for each
// that 'list' lacks.
std::size_t expect_every_pair_within(const NeighbourList& list, const Particles& p, double support, double a) {
  const double chord_support = 2 * std::sin(0.5 * support / a);
  std::size_t in_support = 0;
  for (std::size_t i = 0; i < p.owned; ++i) {
    const std::vector<std::uint32_t> listed(list.index.begin() + static_cast<std::ptrdiff_t>(list.start[i]),
                                            list.index.begin() + static_cast<std::ptrdiff_t>(list.start[i + 1]));
    for (std::size_t j = 0; j < p.owned; ++j) {
      if (j == i || (p.position(i) - p.position(j)).norm() / a >= chord_support) continue;
      ++in_support;
      EXPECT_NE(std::find(listed.begin(), listed.end(), static_cast<std::uint32_t>(j)), listed.end())
          << "pair " << i << ", " << j << " in the support but not in the near list";
    }
  }
  return in_support;
}
} // namespace

// The near list (NeighbourList::build_within()): the pairs of a wider list
// within a smaller skin, in the wider list's order, and still every pair
// within the support after each particle has moved up to half that skin,
// on a coarse set, where chord and arc differ most (a support of 0.25 rad).
TEST(NeighbourLists, NearListKeepsEveryPairWithinTheSupportWhileValid) {
  std::mt19937_64 rng(7);
  const double a = 6.371e6, support = 0.25 * a, wide_skin = 1.0, near_skin = 0.3;
  Particles p = at_points(uniform_set(900, rng), a);
  NeighbourList wide, near;
  wide.build(p, support, wide_skin, a);
  near.build_within(wide, p, support, near_skin, a);
  // A subsequence of the wide list, particle by particle.
  for (std::size_t i = 0; i < p.owned; ++i) {
    std::size_t k = wide.start[i];
    for (std::size_t t = near.start[i]; t < near.start[i + 1]; ++t) {
      while (k < wide.start[i + 1] && wide.index[k] != near.index[t]) ++k;
      ASSERT_LT(k, wide.start[i + 1]) << "particle " << i << ": not in the wide list's order";
      ++k;
    }
  }
  EXPECT_LT(near.pairs(), wide.pairs() * 3 / 4); // (1.3 / 2)^2 of the area, about
  // Every particle moved by just under half the near skin, in a random
  // direction: the near list stays valid and holds every pair in the support.
  move_all(p, 0.5 * near_skin * support * 0.999, a, rng);
  ASSERT_FALSE(near.needs_rebuild(p));
  ASSERT_TRUE(near.moved_beyond(p, 0.25 * near_skin * support)); // the displacements are not trivial
  EXPECT_GT(expect_every_pair_within(near, p, support, a), 10 * p.owned);
}

// A near list built late in the wide list's life (the particles have moved
// 0.4 S since its build, too far for a near skin of 0.3) with the skin
// near_skin_within() allows: every pair within the support while it is
// valid, the second motion just under half that skin.
TEST(NeighbourLists, LateNearListKeepsEveryPairWithinTheSupportWhileValid) {
  std::mt19937_64 rng(11);
  const double a = 6.371e6, support = 0.25 * a, wide_skin = 1.0;
  Particles p = at_points(uniform_set(900, rng), a);
  NeighbourList wide, near;
  wide.build(p, support, wide_skin, a);
  // Unmoved, nearly the wide skin: short of it as the chord is concave in
  // the angle, (2 sin(0.25) - 2 sin(0.125)) / 0.25 = 0.982 at this support.
  EXPECT_NEAR(NeighbourList::near_skin_within(support, wide_skin, a, 0.0), 0.982, 0.001);
  move_all(p, 0.4 * support * 0.999, a, rng);
  ASSERT_FALSE(wide.needs_rebuild(p));
  const double moved = wide.largest_move(p);
  ASSERT_GT(moved, 0.35 * support); // the largest of 900 random motions
  const double skin = NeighbourList::near_skin_within(support, wide_skin, a, moved);
  ASSERT_LT(skin, 0.3);
  ASSERT_GT(skin, 0.15);
  near.build_within(wide, p, support, skin, a);
  move_all(p, 0.5 * skin * support * 0.999, a, rng);
  ASSERT_FALSE(near.needs_rebuild(p));
  ASSERT_TRUE(near.moved_beyond(p, 0.25 * skin * support));
  EXPECT_GT(expect_every_pair_within(near, p, support, a), 10 * p.owned);
}
