// The neighbour grid against brute force, where lon-lat grids go wrong:
// uniform random sets, clusters at both poles, and sets across the 0/360 seam.
#include "solver/neighbour_grid.hpp"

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
