// The consistent operators of the default scheme: the least-squares
// gradient and divergence (solver/sph/gradient_weights.hpp, divergence.hpp), the MLS reconstruction
// (mls_reconstruction.hpp) and the remapping (remapping.hpp). Each is
// checked against an exact field on the sphere at N = 2562 and 10242 and
// must converge at its design order in H (H halves when N quadruples): the
// property the SPH sums lack on disordered sets (docs/design/solver.md).
#include "solver/base/geometry.hpp"
#include "solver/approximation/kernel.hpp"
#include "solver/approximation/mls_reconstruction.hpp"
#include "solver/neighbours/neighbour_list.hpp"
#include "solver/sph/pair_geometry.hpp"
#include "solver/sph/gradient_weights.hpp"
#include "solver/sph/divergence.hpp"
#include "solver/sph/diffusion.hpp"
#include "solver/sph/pair_forces.hpp"
#include "solver/sph/twicing.hpp"
#include "solver/sph/disorder.hpp"
#include "solver/point_sets/quasi_uniform_points.hpp"
#include "solver/output/grid_interpolation.hpp"
#include "solver/remap/remapping.hpp"
#include "solver/file_contract/lat_lon_grid.hpp"

#include <gtest/gtest.h>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <random>

using namespace sphsw;

namespace {
constexpr double a = 6.37122e6;

// A smooth field with structure at several wavenumbers, and its exact
// surface gradient: the tangent part of the Cartesian gradient of the same
// formula in R^3 (any extension off the sphere gives the same tangent part).
double field(const Vec3& n) { return n.x() * n.y() + std::pow(n.z(), 3) + 0.5 * std::sin(3 * n.x()); }
Vec3 field_gradient(const Vec3& n) {
  const Vec3 g(n.y() + 1.5 * std::cos(3 * n.x()), n.x(), 3 * n.z() * n.z());
  return tangent_part(g, n) / a;
}

struct OperatorSetup {
  Particles p;
  NeighbourList list;
  PairGeometry geometry;
  double H = 0;
  std::unique_ptr<SphericalKernel> kernel;
};

// Particles of the set, optionally each moved by 'jitter' spacings in a
// random tangent direction (a disordered arrangement), with u = velocity(n).
template <class Velocity>
OperatorSetup make_setup(std::size_t n, double jitter, Velocity velocity, bool laplacian = false) {
  OperatorSetup s;
  const auto pts = quasi_uniform_points(n, PointSetKind::automatic);
  const double spacing = a * std::sqrt(4 * std::numbers::pi / static_cast<double>(n));
  s.H = 1.5 * spacing;
  s.kernel = std::make_unique<SphericalKernel>(KernelShape::wendland_c2, 2 * s.H, a);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  s.p.resize(pts.size());
  s.p.owned = pts.size();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Vec3 q = pts[i];
    if (jitter > 0) {
      const Vec3 d = tangent_part(Vec3(normal(rng), normal(rng), normal(rng)), q).normalized();
      q = (q + jitter * spacing / a * d).normalized();
    }
    s.p.id[i] = static_cast<std::int64_t>(i);
    s.p.set_position(i, a * q);
    s.p.set_velocity(i, tangent_part(velocity(q), q));
    s.p.m[i] = 1.0;
    s.p.h[i] = field(q);
  }
  s.list.build(s.p, s.kernel->support(), 0.3, a);
  std::vector<double> unused;
  summation_depth(s.p, s.list, *s.kernel, a, s.geometry, unused);
  least_squares_gradient_weights(s.p, a, s.H, 3, s.geometry, laplacian);
  return s;
}

Vec3 zero_velocity(const Vec3&) { return Vec3::Zero(); }

// rms over particles of |grad f_i - exact| / rms |exact|.
double gradient_error(std::size_t n, double jitter) {
  const OperatorSetup s = make_setup(n, jitter, zero_velocity);
  double err = 0, norm = 0;
  for (std::size_t i = 0; i < s.p.owned; ++i) {
    Vec3 g = Vec3::Zero();
    for (std::size_t k = s.geometry.start[i]; k < s.geometry.start[i + 1]; ++k)
      g += Vec3(s.geometry.gx[k], s.geometry.gy[k], s.geometry.gz[k]) * (s.p.h[s.geometry.index[k]] - s.p.h[i]);
    const Vec3 exact = field_gradient(s.p.position(i) / a);
    err += (g - exact).squaredNorm();
    norm += exact.squaredNorm();
  }
  return std::sqrt(err / norm);
}

// H halves from 2562 to 10242; prints the figures (ctest -V shows them).
double order(double coarse, double fine) {
  std::printf("errors %.3e %.3e, order %.2f\n", coarse, fine, std::log2(coarse / fine));
  return std::log2(coarse / fine);
}
} // namespace

TEST(LeastSquaresGradient, ThirdOrderOnTheQuasiUniformSet) {
  const double e1 = gradient_error(2562, 0), e2 = gradient_error(10242, 0);
  // Cubic fit: O(H^3). Measured 5.1e-5 and 3.8e-6 (order 3.75: the
  // icosahedral set's symmetry cancels part of the leading term); the bound
  // 2.7 fails for any second-order operator (the corrected SPH gradient).
  EXPECT_GT(order(e1, e2), 2.7) << e1 << " " << e2;
  EXPECT_LT(e2, 1e-4);
}

TEST(LeastSquaresGradient, StaysThirdOrderOnADisorderedSet) {
  // 30 % of the spacing at random: the SPH sums lose their consistency here,
  // the least-squares fit does not (measured 2.2e-4, 2.7e-5: order 3.0).
  const double e1 = gradient_error(2562, 0.3), e2 = gradient_error(10242, 0.3);
  EXPECT_GT(order(e1, e2), 2.7) << e1 << " " << e2;
}

TEST(LeastSquaresDivergence, ConvergesForADivergentTangentField) {
  // u = P e_z: div_s u = -2 n_z / a on the sphere of radius a. Measured
  // 1.9e-5, 1.2e-6 (order 4.0: the field is a low-degree polynomial).
  auto u = [](const Vec3&) { return Vec3(0, 0, 1); };
  double e[2];
  int k = 0;
  for (std::size_t n : {2562, 10242}) {
    const OperatorSetup s = make_setup(n, 0.3, u);
    std::vector<double> div;
    surface_divergence(s.p, s.geometry, div);
    double err = 0, norm = 0;
    for (std::size_t i = 0; i < s.p.owned; ++i) {
      const double exact = -2 * s.p.z[i] / (a * a);
      err += std::pow(div[i] - exact, 2);
      norm += exact * exact;
    }
    e[k++] = std::sqrt(err / norm);
  }
  EXPECT_GT(order(e[0], e[1]), 2.7) << e[0] << " " << e[1];
}

TEST(LeastSquaresDivergence, SolidBodyRotationIsDivergenceFree) {
  // u = Omega x X has zero divergence; the fit's error is O(H^3) of |u|/a.
  auto u = [](const Vec3& n) -> Vec3 { return Vec3(0.3, -0.2, 1.0).cross(n) * 40.0; };
  const OperatorSetup s = make_setup(10242, 0.3, u);
  std::vector<double> div;
  surface_divergence(s.p, s.geometry, div);
  double worst = 0;
  for (double d : div) worst = std::max(worst, std::abs(d));
  // |u| / a = 6.3e-6 1/s; measured max 1.2e-10 1/s (a rigid rotation is
  // linear in X, which the cubic fit nearly reproduces: the projection adds
  // terms of degree 4 and up). The bound, 1e-3 of |u| / a, is 50 times that.
  std::printf("max |div| %.3e 1/s\n", worst);
  EXPECT_LT(worst, 1e-3 * 40.0 / a);
}

TEST(MlsReconstruction, ThirdOrderAtArbitraryPoints) {
  double e[2];
  int k = 0;
  for (std::size_t n : {2562, 10242}) {
    const OperatorSetup s = make_setup(n, 0.3, zero_velocity);
    std::vector<Vec3> unit(s.p.owned);
    for (std::size_t j = 0; j < s.p.owned; ++j) unit[j] = s.p.position(j) / a;
    const MlsReconstruction mls(unit, *s.kernel, a, s.H, 2);
    std::mt19937 rng(3);
    std::normal_distribution<double> normal;
    std::vector<std::uint32_t> index;
    std::vector<double> weight;
    double err = 0, norm = 0;
    for (int t = 0; t < 2000; ++t) {
      const Vec3 q = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
      ASSERT_TRUE(mls.weights(q, index, weight));
      double value = 0, total = 0;
      for (std::size_t m = 0; m < index.size(); ++m) {
        value += weight[m] * s.p.h[index[m]];
        total += weight[m];
      }
      EXPECT_NEAR(total, 1.0, 1e-10); // the constant is in the basis
      err += std::pow(value - field(q), 2);
      norm += std::pow(field(q), 2);
    }
    EXPECT_EQ(mls.fallbacks(), 0u);
    e[k++] = std::sqrt(err / norm);
  }
  // Quadratic MLS: O(H^3).
  EXPECT_GT(order(e[0], e[1]), 2.7) << e[0] << " " << e[1];
}

// The remap's twicing from the pair geometry (twice_at_particles()) is the
// MLS reconstruction's (MlsReconstruction::twice(), by its grid search) to
// round-off: the same fit over the same particles, summed in another order
// and with W_ij from the pair pass's chords. On a disordered set, where the
// fit's smoothing S f - f is not small, so that a wrong fit could not pass.
TEST(Remapping, TwicingFromThePairsIsTheSearchedOne) {
  auto u = [](const Vec3& n) -> Vec3 { return Vec3(0, 0, 1).cross(n) * 30.0; };
  const OperatorSetup s = make_setup(2562, 0.3, u);
  std::vector<double> f(s.p.h), v(s.p.v);
  std::vector<std::vector<double>> twiced;
  const std::size_t fallbacks =
      twice_at_particles(s.p, s.geometry, s.kernel->value(0.0), a, s.H, 2, {&f, &v}, twiced);
  EXPECT_EQ(fallbacks, 0u);
  std::vector<Vec3> unit(s.p.owned);
  for (std::size_t j = 0; j < s.p.owned; ++j) unit[j] = s.p.position(j) / a;
  const MlsReconstruction mls(unit, *s.kernel, a, s.H, 2);
  std::vector<double> searched_f(f), searched_v(v);
  mls.twice({&searched_f, &searched_v});
  double f_scale = 0, v_scale = 0, f_moved = 0, f_difference = 0, v_difference = 0;
  for (std::size_t i = 0; i < s.p.owned; ++i) {
    f_scale = std::max(f_scale, std::abs(f[i]));
    v_scale = std::max(v_scale, std::abs(v[i]));
    f_moved = std::max(f_moved, std::abs(searched_f[i] - f[i]));
    f_difference = std::max(f_difference, std::abs(twiced[0][i] - searched_f[i]));
    v_difference = std::max(v_difference, std::abs(twiced[1][i] - searched_v[i]));
  }
  std::printf("twicing: smoothing %.2e, pairs against search %.2e (f), %.2e (v), relative to the field\n",
              f_moved / f_scale, f_difference / f_scale, v_difference / v_scale);
  // The smoothing is a few 1e-4 of the field here; the two agree to about
  // 1e-15 of it (round-off of ~28-term sums of weights near 1): 1e-12 is far
  // from both.
  EXPECT_GT(f_moved, 1e-6 * f_scale);
  EXPECT_LT(f_difference, 1e-12 * f_scale);
  EXPECT_LT(v_difference, 1e-12 * v_scale);
}

TEST(Remapping, ConservesMassAndIsAccurate) {
  auto u = [](const Vec3& n) -> Vec3 { return Vec3(0, 0, 1).cross(n) * 30.0; };
  const OperatorSetup s = make_setup(2562, 0.3, u);
  Particles flow = s.p;
  for (std::size_t j = 0; j < flow.owned; ++j) {
    flow.h[j] = 5000 + 1000 * field(flow.position(j) / a);
    flow.m[j] = 1e9 * (1.0 + 0.01 * std::sin(static_cast<double>(j)));
  }
  const ReferenceSet ref = make_reference_set(quasi_uniform_points(2562, PointSetKind::automatic), *s.kernel, a, 0.3);
  RemapOutcome outcome;
  const Particles fresh = remap_to_reference_set(flow, ref, *s.kernel, a, s.H, 0.3, RemapMethod{}, {}, {}, outcome);
  double before = 0, after = 0;
  for (std::size_t j = 0; j < flow.owned; ++j) before += flow.m[j];
  for (std::size_t k = 0; k < fresh.owned; ++k) after += fresh.m[k];
  // Scaled to the old total: round-off of two sums of 2562 terms.
  EXPECT_NEAR(after / before, 1.0, 1e-14);
  double worst_h = 0, worst_u = 0;
  for (std::size_t k = 0; k < fresh.owned; ++k) {
    const Vec3 n = fresh.position(k) / a;
    worst_h = std::max(worst_h, std::abs(fresh.h[k] / outcome.mass_scale - (5000 + 1000 * field(n))));
    worst_u = std::max(worst_u, (fresh.velocity(k) - u(n)).norm());
    EXPECT_NEAR(fresh.velocity(k).dot(n), 0.0, 1e-12); // tangent
  }
  // O(H^3) at N = 2562 (H/a = 0.105) on 30 % jittered particles: measured
  // max errors 0.79 m of the 1000 m amplitude and 2.7e-4 m/s of 30 m/s (the
  // rigid rotation is nearly linear) with plain MLS, 0.55 m and 1.1e-4 m/s
  // with twicing (the default); bounds 2.5 and 4 times the plain ones.
  std::printf("remap: mass ratio - 1 = %.2e, max h error %.3e m, max u error %.3e m/s\n", after / before - 1,
              worst_h, worst_u);
  EXPECT_LT(worst_h, 2.0) << worst_h;
  EXPECT_LT(worst_u, 1e-3) << worst_u;
}

// Twicing removes the smoothing bias that makes repeated remaps damp a
// narrow flow. A Gaussian ridge in latitude of width sigma = 0.08 rad (the
// core of Galewsky's jet: its profile near the centre is a Gaussian of
// sigma = d^2 / sqrt(2), d the half-width 0.337 rad) is remapped ten times
// from a 30 %-jittered set of N = 10242 onto the reference set and back to
// the jittered positions: ten remaps, like 100 steps of the default scheme.
TEST(Remapping, TwicingRemovesTheSmoothingBias) {
  const double sigma = 0.08;
  auto ridge = [&](const Vec3& n) { return std::exp(-0.5 * std::pow((std::asin(n.z()) - 0.785) / sigma, 2)); };
  const OperatorSetup s = make_setup(10242, 0.3, zero_velocity);
  const ReferenceSet ref = make_reference_set(quasi_uniform_points(10242, PointSetKind::automatic), *s.kernel, a, 0.3);
  std::vector<Vec3> jittered(s.p.owned);
  for (std::size_t j = 0; j < s.p.owned; ++j) jittered[j] = s.p.position(j) / a;
  ReferenceSet back;
  back.points = jittered;
  back.volume.assign(s.p.owned, 1.0);
  auto ten_remaps = [&](bool twicing) {
    Particles flow = s.p;
    for (std::size_t j = 0; j < flow.owned; ++j) {
      flow.h[j] = 1000 + 100 * ridge(jittered[j]);
      flow.m[j] = flow.h[j];
    }
    RemapMethod method;
    method.twicing = twicing;
    RemapOutcome outcome;
    for (int k = 0; k < 10; ++k)
      flow = remap_to_reference_set(flow, k % 2 == 0 ? ref : back, *s.kernel, a, s.H, 0.3, method, {}, {}, outcome);
    double err = 0, norm = 0;
    for (std::size_t j = 0; j < flow.owned; ++j) {
      err += std::pow(flow.h[j] - (1000 + 100 * ridge(jittered[j])), 2);
      norm += std::pow(100 * ridge(jittered[j]), 2);
    }
    return std::sqrt(err / norm);
  };
  const double plain = ten_remaps(false), twiced = ten_remaps(true);
  std::printf("ten remaps of the ridge: rms error / rms ridge: mls %.3e, twicing %.3e\n", plain, twiced);
  // Measured: mls 2.53e-2, twicing 5.42e-3 (4.7x). Twicing must take out
  // at least two thirds of the bias; the rest is its O(b^2) and O(H b) part
  // and the plain fits' own error at the jittered points.
  EXPECT_LT(twiced, plain / 3) << plain << " " << twiced;
  EXPECT_LT(twiced, 1e-2) << twiced;
}

// The output grid's twicing: the same ridge on the icosahedral set of
// N = 10242, regular (as right after a remap) and 10 %-jittered,
// reconstructed on the 1-degree grid by MLS and by MLS with twicing
// (--output-reconstruction twicing, the default).
TEST(OutputReconstruction, TwicingRemovesTheSmoothingBias) {
  const double sigma = 0.08;
  auto ridge = [&](const Vec3& n) { return std::exp(-0.5 * std::pow((std::asin(n.z()) - 0.785) / sigma, 2)); };
  const auto grid = format::LatLonGrid::one_degree(a);
  auto error = [&](double jitter, OutputReconstruction how) {
    OperatorSetup s = make_setup(10242, jitter, zero_velocity);
    for (std::size_t j = 0; j < s.p.owned; ++j) s.p.h[j] = 100 * ridge(s.p.position(j) / a);
    const GridFields f = interpolate_to_grid(s.p, {}, *s.kernel, a, grid, how, s.H);
    double err = 0, norm = 0;
    for (std::size_t i = 0; i < grid.nlat(); ++i)
      for (std::size_t k = 0; k < grid.nlon(); ++k) {
        const double exact = 100 * ridge(grid.position(i, k, 1.0));
        err += std::pow(f.h[grid.index(i, k)] - exact, 2);
        norm += exact * exact;
      }
    return std::sqrt(err / norm);
  };
  for (const double jitter : {0.0, 0.1}) {
    const double plain = error(jitter, OutputReconstruction::mls);
    const double twiced = error(jitter, OutputReconstruction::twicing);
    std::printf("ridge on the 1-degree grid, jitter %.1f: rms error / rms ridge: mls %.3e, twicing %.3e\n", jitter,
                plain, twiced);
    // On the regular set the error is the fit's bias, which twicing takes
    // out; with jitter the odd, O(H^3) terms of the disorder remain, which
    // it does not. Measured: regular 2.96e-3 / 3.30e-4 (9.0x), 10 % jitter
    // 3.23e-3 / 1.04e-3 (3.1x); bounds at about half those gains.
    EXPECT_LT(twiced, plain / (jitter == 0 ? 4 : 2)) << plain << " " << twiced;
  }
}

namespace {
// Spherical harmonics of degree 2 and 3 (harmonic homogeneous polynomials
// restricted to the unit sphere): lap_s Y_l = -l (l + 1) Y_l / a^2.
double y2(const Vec3& n) { return n.x() * n.y(); }
double y3(const Vec3& n) { return n.x() * n.y() * n.z(); }
// Their surface gradients on the unit sphere (the tangent part of the R^3
// gradient of the same polynomial).
Vec3 grad_y2(const Vec3& n) { return tangent_part(Vec3(n.y(), n.x(), 0), n); }
Vec3 grad_y3(const Vec3& n) { return tangent_part(Vec3(n.y() * n.z(), n.x() * n.z(), n.x() * n.y()), n); }

// rms over particles of |lap_s f_i - exact| / rms |exact| for
// f = Y2 + Y3 (+ 0.2 sin 3x, not an eigenfunction: its lap_s from the
// formula for a function of n through the R^3 derivatives,
// lap_s F = lap F - 2 n . grad F - n^T (Hess F) n on the unit sphere).
double scalar_laplacian_error(std::size_t n, double jitter) {
  const OperatorSetup s = make_setup(n, jitter, zero_velocity, true);
  std::vector<double> f(s.p.size()), lap;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    const Vec3 q = s.p.position(i) / a;
    f[i] = y2(q) + y3(q) + 0.2 * std::sin(3 * q.x());
  }
  surface_laplacian(s.p, s.geometry, f, lap);
  double err = 0, norm = 0;
  for (std::size_t i = 0; i < s.p.owned; ++i) {
    const Vec3 q = s.p.position(i) / a;
    // F = 0.2 sin 3x: lap F = -1.8 sin 3x, grad F = (0.6 cos 3x, 0, 0),
    // Hess F = diag(-1.8 sin 3x, 0, 0).
    const double sine = 0.2 * std::sin(3 * q.x());
    const double lap_sine = -9 * sine - 2 * q.x() * 0.6 * std::cos(3 * q.x()) + 9 * sine * q.x() * q.x();
    const double exact = (-6 * y2(q) - 12 * y3(q) + lap_sine) / (a * a);
    err += std::pow(lap[i] - exact, 2);
    norm += exact * exact;
  }
  return std::sqrt(err / norm);
}

// The velocity's diffusion P(lap_s u_cart) of a tangent field with a
// divergent and a rotational part of different degrees, u = U (grad_s Y2 +
// n x grad_s Y3), against its Hodge vector Laplacian
// grad(div u) - curl(curl u) = -U (6 grad_s Y2 + 12 n x grad_s Y3) / a^2;
// rms relative error. Also the largest sum_j |L_ij| H^2 (the diffusive
// step's constant, Simulation::diffusive_time_step()).
constexpr double U = 20.0; // [m/s]
double vector_laplacian_error(std::size_t n, double jitter, double* largest_weight_sum = nullptr) {
  auto u = [](const Vec3& q) -> Vec3 { return U * (grad_y2(q) + q.cross(grad_y3(q))); };
  const OperatorSetup s = make_setup(n, jitter, u, true);
  std::vector<double> ax(s.p.owned, 0.0), ay(s.p.owned, 0.0), az(s.p.owned, 0.0);
  add_velocity_diffusion(s.p, s.geometry, 1.0, a, ax, ay, az);
  double err = 0, norm = 0, largest = 0;
  for (std::size_t i = 0; i < s.p.owned; ++i) {
    const Vec3 q = s.p.position(i) / a;
    const Vec3 exact = -U * (6 * grad_y2(q) + 12 * q.cross(grad_y3(q))) / (a * a);
    err += (Vec3(ax[i], ay[i], az[i]) - exact).squaredNorm();
    norm += exact.squaredNorm();
    double sum = 0;
    for (std::size_t k = s.geometry.start[i]; k < s.geometry.start[i + 1]; ++k) sum += std::abs(s.geometry.lap[k]);
    largest = std::max(largest, sum * s.H * s.H);
  }
  if (largest_weight_sum) *largest_weight_sum = largest;
  return std::sqrt(err / norm);
}
} // namespace

TEST(LeastSquaresLaplacian, SecondOrderForAScalarOrderedOrNot) {
  // The cubic fit's second derivatives: O(H^2). On the quasi-uniform set
  // and with 30 % of the spacing at random (where an SPH Laplacian is not
  // consistent). Measured 5.29e-3, 1.33e-3 (order 1.99) on both; the bound
  // 1.7 fails for a first-order operator, and 2.7e-3 is twice the fine error.
  for (double jitter : {0.0, 0.3}) {
    const double e1 = scalar_laplacian_error(2562, jitter), e2 = scalar_laplacian_error(10242, jitter);
    EXPECT_GT(order(e1, e2), 1.7) << jitter << ": " << e1 << " " << e2;
    EXPECT_LT(e2, 2.7e-3) << jitter;
  }
}

TEST(LeastSquaresLaplacian, VelocityDiffusionIsTheHodgeLaplacian) {
  // P(lap_s u_cart) converges to grad(div u) - curl(curl u) at second order
  // for a field whose divergent (degree 2) and rotational (degree 3) parts
  // have different eigenvalues: a projector or curvature term amiss leaves
  // an error of O(1) that does not fall with H (e.g. the rough Laplacian,
  // which differs by u / a^2: 1/6 to 1/12 of the field's). Measured
  // 4.96e-3, 1.25e-3 (order 1.99) ordered and disordered alike; the bound
  // on the fine error is twice it. The largest sum_j |L_ij| H^2, the
  // diffusive step's constant, measured 4.0 ordered and 5.3 disordered.
  for (double jitter : {0.0, 0.3}) {
    double c1 = 0, c2 = 0;
    const double e1 = vector_laplacian_error(2562, jitter, &c1), e2 = vector_laplacian_error(10242, jitter, &c2);
    std::printf("largest sum_j |L_ij| H^2: %.2f at N = 2562, %.2f at N = 10242 (jitter %.1f)\n", c1, c2, jitter);
    EXPECT_GT(order(e1, e2), 1.7) << jitter << ": " << e1 << " " << e2;
    EXPECT_LT(e2, 2.5e-3) << jitter;
    // The step's limit, 0.5 / (nu max sum |L_ij|), stays above H^2 / (20 nu)
    // on these sets (docs/design/method.md, "Diffusion").
    EXPECT_LT(c2, 10.0) << jitter;
  }
}
