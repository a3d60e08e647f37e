// Kernel normalisation on the sphere, and what the summation depth does
// with a constant depth.
#include "solver/approximation/kernel.hpp"
#include "solver/remap/mass_fit.hpp"
#include "solver/neighbours/neighbour_list.hpp"
#include "solver/sph/pair_geometry.hpp"
#include "solver/sph/gradient_weights.hpp"
#include "solver/sph/divergence.hpp"
#include "solver/sph/pair_forces.hpp"
#include "solver/sph/twicing.hpp"
#include "solver/sph/disorder.hpp"
#include "solver/point_sets/quasi_uniform_points.hpp"

#include <gtest/gtest.h>
#include <numbers>

using namespace sphsw;

namespace {
constexpr double a = 6.37122e6;

// Independent check of the normalisation: midpoint rule in the angle with
// 200000 intervals (error ~1e-11 for these smooth integrands).
double sphere_integral(const SphericalKernel& k) {
  const int n = 200000;
  const double smax = k.support() / a, ds = smax / n;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double s = (i + 0.5) * ds;
    sum += k.value(a * s) * std::sin(s) * ds;
  }
  return 2 * std::numbers::pi * a * a * sum;
}

Particles uniform_particles(std::size_t n, double depth, double* spacing, PointSetKind kind = PointSetKind::automatic) {
  const auto pts = quasi_uniform_points(n, kind);
  Particles p;
  p.resize(pts.size());
  p.owned = pts.size();
  const double area = 4 * std::numbers::pi * a * a / static_cast<double>(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    p.id[i] = static_cast<std::int64_t>(i);
    p.set_position(i, a * pts[i]);
    p.m[i] = depth * area;
  }
  *spacing = std::sqrt(area);
  return p;
}
} // namespace

TEST(Kernel, NormalisedOnTheSphere) {
  for (auto shape : {KernelShape::wendland_c2, KernelShape::wendland_c4})
    for (double support : {50e3, 600e3, 3000e3}) {
      const SphericalKernel k(shape, support, a);
      EXPECT_NEAR(sphere_integral(k), 1.0, 1e-9) << kernel_shapes.name(shape) << " R = " << support;
    }
}

TEST(Kernel, DerivativeMatchesFiniteDifference) {
  for (auto shape : {KernelShape::wendland_c2, KernelShape::wendland_c4}) {
    const SphericalKernel k(shape, 600e3, a);
    for (double r = 10e3; r < 600e3; r += 37e3) {
      const double d = 1.0, fd = (k.value(r + d) - k.value(r - d)) / (2 * d);
      // Central difference error ~ d^2 W''' / 6, far below 1e-6 of |W'|max.
      EXPECT_NEAR(k.derivative(r), fd, 1e-6 * std::abs(k.derivative(300e3)));
    }
    EXPECT_EQ(k.value(600e3), 0.0);
    EXPECT_EQ(k.derivative(0.0), 0.0);
  }
}

TEST(SummationDepth, ConstantDepthWithUniformMasses) {
  // Equal masses h0 * (4 pi a^2 / N) on a Fibonacci set (equal area per point
  // by construction): the sum is h0 times the kernel's discrete partition of
  // unity sum_j V W_ij, whose error at a fixed neighbour count does not fall
  // with N. Measured with C2 at eta = 1.5 (28 neighbours): max deviation
  // 2.57e-2 and mean bias +5.2e-3 at both N = 2562 and N = 10242. The bounds
  // (3.5e-2, 8e-3) fail on a wrong normalisation (O(1e-1)), on one missed
  // neighbour (1/28 = 3.6e-2 at that particle, on top of the 2.6e-2), or if
  // the error starts to depend on N. A wider kernel must do better (eta = 2.5:
  // the partition of unity is a finer quadrature of the same integral).
  double previous = -1;
  for (std::size_t n : {2562u, 10242u}) {
    for (double eta : {1.5, 2.5}) {
      double dx = 0;
      Particles p = uniform_particles(n, 1000.0, &dx, PointSetKind::fibonacci);
      const SphericalKernel k(KernelShape::wendland_c2, 2 * eta * dx, a);
      NeighbourList list;
      list.build(p, k.support(), 0.0, a);
      PairGeometry g;
      std::vector<double> h;
      summation_depth(p, list, k, a, g, h);
      double worst = 0, mean = 0;
      for (double x : h) {
        worst = std::max(worst, std::abs(x / 1000.0 - 1));
        mean += x / 1000.0 / static_cast<double>(h.size());
      }
      if (eta == 1.5) {
        EXPECT_LT(worst, 3.5e-2) << "N = " << n;
        EXPECT_NEAR(mean, 1.0, 8e-3) << "N = " << n;
        if (previous > 0) {
          EXPECT_NEAR(worst, previous, 0.2 * previous) << "error depends on N";
        }
        previous = worst;
      } else {
        EXPECT_LT(worst, 0.5 * previous) << "wider kernel, N = " << n;
      }
    }
  }
}

TEST(SummationDepth, FittedMassesReproduceTheDepth) {
  // After the mass fit the summation reproduces any smooth depth at the
  // particles to the linear solver's tolerance (1e-14 relative residual;
  // allow 1e-12 for the conditioning of A).
  double dx = 0;
  Particles p = uniform_particles(2562, 1000.0, &dx);
  const SphericalKernel k(KernelShape::wendland_c2, 3.0 * dx, a);
  NeighbourList list;
  list.build(p, k.support(), 0.1, a);
  std::vector<double> target(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) target[i] = 1000.0 + 300.0 * p.z[i] / a * p.z[i] / a + 50 * p.x[i] / a;
  const MassFitReport r = fit_masses(p, list, k, a, target);
  EXPECT_LT(r.max_relative_error, 1e-12);
  EXPECT_GT(r.min_mass, 0.0);
  PairGeometry g;
  std::vector<double> h;
  summation_depth(p, list, k, a, g, h);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(h[i], target[i], 1e-12 * 1300.0);
}

TEST(ParticleSet, IcosahedralCountsAndQuality) {
  for (int k = 0; k <= 5; ++k) {
    const auto p = icosahedral_points(k);
    EXPECT_EQ(p.size(), 10u * (1u << (2 * k)) + 2u);
  }
  EXPECT_TRUE(is_icosahedral_count(10242));
  EXPECT_FALSE(is_icosahedral_count(10000));
  // Fibonacci otherwise, with the asked-for count.
  EXPECT_EQ(quasi_uniform_points(5000, PointSetKind::automatic).size(), 5000u);
  // Quasi-uniform: nearest-neighbour distances within a factor 0.7 of the mean.
  for (std::size_t n : {2562u, 5000u}) {
    const auto q = point_set_quality(quasi_uniform_points(n, PointSetKind::automatic));
    EXPECT_GT(q.ratio(), 0.7) << n;
    const double expected = std::sqrt(4 * std::numbers::pi / static_cast<double>(n));
    EXPECT_NEAR(q.mean_nearest / expected, 1.05, 0.1) << n; // hexagonal packing: 1.075
  }
}
