// sphsw run --jitter: the disordered particle set (particle_set.hpp).
#include "solver/base/geometry.hpp"
#include "solver/point_sets/quasi_uniform_points.hpp"

#include <gtest/gtest.h>
#include <cmath>
#include <numbers>

using namespace sphsw;

namespace {
double mean_spacing(std::size_t n) { return std::sqrt(4 * std::numbers::pi / static_cast<double>(n)); }
} // namespace

TEST(JitteredPoints, EachPointMovesByExactlyTheFractionOfTheSpacing) {
  for (auto kind : {PointSetKind::icosahedral, PointSetKind::fibonacci}) {
    const auto base = quasi_uniform_points(2562, kind);
    const auto moved = jittered_points(base, 0.2, 1);
    ASSERT_EQ(moved.size(), base.size());
    const double step = 0.2 * mean_spacing(base.size());
    for (std::size_t k = 0; k < base.size(); ++k) {
      // the move is along a great circle by 'step' radians, then normalised:
      // the angle is exact to a few ulp of the unit vectors (1e-15)
      EXPECT_NEAR(central_angle(base[k], moved[k]), step, 1e-14) << "point " << k;
      EXPECT_NEAR(moved[k].norm(), 1.0, 1e-15);
    }
  }
}

TEST(JitteredPoints, DirectionsAreSpreadAndTheSetStaysApart) {
  const auto base = quasi_uniform_points(10242, PointSetKind::icosahedral);
  const auto moved = jittered_points(base, 0.4, 7);
  // Directions uniform on the circle: the mean displacement vector of many
  // points is small against one displacement (a sum of 10242 random unit
  // vectors has length ~ sqrt(10242) = 101, 1 % of the 10242 a common
  // direction would give; 5 % is far outside chance).
  Vec3 sum = Vec3::Zero();
  for (std::size_t k = 0; k < base.size(); ++k) sum += (moved[k] - base[k]).normalized();
  EXPECT_LT(sum.norm(), 0.05 * static_cast<double>(base.size()));
  // The option's upper bound, 0.4: no two particles meet (run_settings.cpp);
  // the closest pair is at least 0.86 - 0.8 spacings apart.
  const auto q = point_set_quality(moved);
  EXPECT_GT(q.min_nearest, 0.05 * mean_spacing(base.size()));
}

TEST(JitteredPoints, DeterministicBySeedAndZeroIsTheSet) {
  const auto base = quasi_uniform_points(642, PointSetKind::automatic);
  const auto a = jittered_points(base, 0.2, 3), b = jittered_points(base, 0.2, 3), c = jittered_points(base, 0.2, 4);
  std::size_t differ = 0;
  for (std::size_t k = 0; k < base.size(); ++k) {
    EXPECT_EQ(a[k], b[k]) << "the same seed gives the same set, bit for bit";
    differ += a[k] != c[k];
  }
  EXPECT_EQ(differ, base.size()) << "another seed moves every point elsewhere";
  const auto none = jittered_points(base, 0.0, 3);
  for (std::size_t k = 0; k < base.size(); ++k) EXPECT_EQ(none[k], base[k]);
  // initial_points is the set the run starts from and remaps onto
  const auto start = initial_points(642, PointSetKind::automatic, 0.2, 3);
  for (std::size_t k = 0; k < base.size(); ++k) EXPECT_EQ(start[k], a[k]);
}
