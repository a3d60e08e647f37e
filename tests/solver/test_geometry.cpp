// Geometry on the sphere: distances and tangents (the drift and the
// rotation: test_particle_motion.cpp).
#include "solver/base/geometry.hpp"

#include <gtest/gtest.h>
#include <random>

using namespace sphsw;

namespace {
Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}
Vec3 random_tangent(const Vec3& n, std::mt19937_64& rng) { return tangent_part(random_unit(rng), n).normalized(); }
} // namespace

TEST(Geometry, GreatCircleDistanceIsSymmetric) {
  std::mt19937_64 rng(1);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 a = random_unit(rng), b = random_unit(rng);
    // atan2(|a x b|, a . b) uses |a x b| = |b x a| and a . b = b . a, each
    // rounded the same way up to operand order: equal to a few ulp.
    EXPECT_NEAR(central_angle(a, b), central_angle(b, a), 4e-16);
  }
}

TEST(Geometry, GreatCircleDistanceAccurateForCloseParticles) {
  std::mt19937_64 rng(2);
  for (double delta : {1e-2, 1e-4, 1e-6, 1e-8}) {
    for (int k = 0; k < 200; ++k) {
      const Vec3 n = random_unit(rng), e = random_tangent(n, rng);
      const Vec3 m = std::cos(delta) * n + std::sin(delta) * e;
      // Each component of n and m carries a rounding of 1.1e-16, so |n x m|
      // is known to about 4e-16 absolute; the angle inherits that. At
      // delta = 1e-8 acos(n . m) would be wrong by ~1e-8 (n . m rounds to 1).
      EXPECT_NEAR(central_angle(n, m), delta, 1e-15) << "delta " << delta;
      EXPECT_NEAR(great_circle_distance(n, m, 6.37122e6), 6.37122e6 * delta, 6.37122e6 * 1e-15);
    }
  }
}

TEST(Geometry, AwayTangentIsUnitAndOrthogonalToPosition) {
  std::mt19937_64 rng(3);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 a = random_unit(rng);
    const Vec3 b = (a + 0.05 * random_unit(rng)).normalized();
    const Vec3 t = away_tangent(a, b);
    // c n_i - n_j carries ~2 ulp per component; dividing by s = sin(angle)
    // scales that absolute round-off by 1/s.
    const double s = a.cross(b).norm();
    EXPECT_NEAR(t.dot(a), 0.0, 8e-16 / s);
    EXPECT_NEAR(t.norm(), 1.0, 8e-16 / s);
    EXPECT_LT(t.dot(b), 0.0); // points away from b
    // It lies in the plane of the great circle through a and b.
    EXPECT_NEAR(t.dot(a.cross(b).normalized()), 0.0, 8e-16 / s);
  }
}

TEST(Geometry, CentralAngleFromChordMatchesAtan2Form) {
  std::mt19937_64 rng(5);
  // Up to 1.7 rad, the widest support allowed (eta 6 at N = 642); near the
  // antipode asin(d/2) is ill-conditioned, and no pair loop goes there.
  for (double delta : {1e-8, 1e-5, 1e-3, 0.02, 0.1, 0.19, 0.2, 0.21, 0.5, 1.0, 1.7}) {
    for (int k = 0; k < 100; ++k) {
      const Vec3 n = random_unit(rng), e = random_tangent(n, rng);
      const Vec3 m = std::cos(delta) * n + std::sin(delta) * e;
      // Both forms are accurate to a few ulp of the angle (the series branch
      // is exact to round-off below chord 0.2, asin above it).
      EXPECT_NEAR(central_angle_from_chord((n - m).norm()), central_angle(n, m), 2e-15 * std::max(1.0, delta))
          << "delta " << delta;
    }
  }
}
