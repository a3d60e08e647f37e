// The pair passes compiled for each instruction set (instruction_set.hpp)
// and the batched least-squares fit (polynomial_fit_batch.hpp): the same
// results to the bit on every set this machine runs, and the weights of the
// one-particle fit (LocalPolynomialFit) to round-off, fallbacks included;
// the depth pass's short form (pair_weights) the full one's pairs, and with
// the fit in one sweep the two passes'; and the
// batched MLS reconstruction the one-query fit.
#include "solver/base/geometry.hpp"
#include "solver/base/instruction_set.hpp"
#include "solver/approximation/kernel.hpp"
#include "solver/approximation/local_polynomial_fit.hpp"
#include "solver/approximation/mls_reconstruction.hpp"
#include "solver/neighbours/neighbour_grid.hpp"
#include "solver/neighbours/neighbour_list.hpp"
#include "solver/sph/pair_geometry.hpp"
#include "solver/sph/gradient_weights.hpp"
#include "solver/sph/divergence.hpp"
#include "solver/sph/pair_forces.hpp"
#include "solver/sph/twicing.hpp"
#include "solver/sph/disorder.hpp"
#include "solver/point_sets/quasi_uniform_points.hpp"

#include <gtest/gtest.h>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

using namespace sphsw;

namespace {
constexpr double a = 6.37122e6;

struct Arrangement {
  Particles p;
  NeighbourList list;
  double H = 0;
  std::unique_ptr<SphericalKernel> kernel;
};

// The quasi-uniform set of n points, each moved by 30 % of the spacing in a
// random tangent direction; kernel support 'support_in_H' smoothing lengths.
Arrangement disordered_set(std::size_t n, double support_in_H) {
  Arrangement s;
  const auto pts = quasi_uniform_points(n, PointSetKind::automatic);
  const double spacing = a * std::sqrt(4 * std::numbers::pi / static_cast<double>(n));
  s.H = 1.5 * spacing;
  s.kernel = std::make_unique<SphericalKernel>(KernelShape::wendland_c2, support_in_H * s.H, a);
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  s.p.resize(pts.size());
  s.p.owned = pts.size();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec3 d = tangent_part(Vec3(normal(rng), normal(rng), normal(rng)), pts[i]).normalized();
    const Vec3 q = (pts[i] + 0.3 * spacing / a * d).normalized();
    s.p.id[i] = static_cast<std::int64_t>(i);
    s.p.set_position(i, a * q);
    s.p.m[i] = 1.0 + 0.1 * q.z();
    s.p.h[i] = 1.0;
  }
  s.list.build(s.p, s.kernel->support(), 0.3, a);
  return s;
}

template <class T> bool same_bits(const std::vector<T>& x, const std::vector<T>& y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(T)) == 0;
}

// The weights of particle i by LocalPolynomialFit: the highest degree from
// 'degree' down whose fit is determined (zeros if none is).
void one_particle_weights(const Particles& p, const PairGeometry& g, std::size_t i, double H, int degree,
                          std::vector<Vec3>& weights, int& fallbacks) {
  const TangentFrame frame(p.position(i) / a);
  const std::size_t begin = g.start[i], n = g.start[i + 1] - begin;
  std::vector<double> xi(n), eta(n), c1(n), c2(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 d = p.position(g.index[begin + k]) / a - frame.n;
    xi[k] = d.dot(frame.e1) * a / H;
    eta[k] = d.dot(frame.e2) * a / H;
  }
  weights.assign(n, Vec3::Zero());
  FitWorkspace workspace;
  for (int order = degree; order >= 1; --order) {
    const bool solved = with_polynomial_fit<false>(order, workspace, [&](auto fit) {
      if (!fit.fit(n, xi.data(), eta.data(), &g.w[begin])) return false;
      fit.sample_weights(fit.xi_term(), c1.data(), fit.eta_term(), c2.data());
      return true;
    });
    if (!solved) {
      ++fallbacks;
      continue;
    }
    for (std::size_t k = 0; k < n; ++k) weights[k] = (c1[k] * frame.e1 + c2[k] * frame.e2) / H;
    return;
  }
}

// Largest difference between the batched weights and the one-particle ones,
// relative to the particle's largest weight, over the particles with
// between 'fewest' and 'most' pairs; counts the one-particle fallbacks of
// those particles.
double batched_against_one_particle(const Arrangement& s, const PairGeometry& g, std::size_t fewest,
                                    std::size_t most, int& fallbacks) {
  double worst = 0;
  std::vector<Vec3> reference;
  for (std::size_t i = 0; i < s.p.owned; ++i) {
    const std::size_t n = g.start[i + 1] - g.start[i];
    if (n < fewest || n > most) continue;
    one_particle_weights(s.p, g, i, s.H, 3, reference, fallbacks);
    double difference = 0, largest = 0;
    for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) {
      const Vec3 batched(g.gx[k], g.gy[k], g.gz[k]);
      difference = std::max(difference, (batched - reference[k - g.start[i]]).norm());
      largest = std::max(largest, reference[k - g.start[i]].norm());
    }
    if (largest > 0) worst = std::max(worst, difference / largest);
  }
  return worst;
}
} // namespace

TEST(InstructionSets, PairPassesGiveTheSameBitsOnEverySet) {
  const auto sets = available_instruction_sets();
  if (sets.size() < 2) GTEST_SKIP() << "this machine runs only the baseline instruction set: nothing to compare";
  const Arrangement s = disordered_set(2562, 2.0);
  PairGeometry base;
  std::vector<double> base_depth;
  summation_depth(s.p, s.list, *s.kernel, a, base, base_depth, InstructionSet::baseline);
  least_squares_gradient_weights(s.p, a, s.H, 3, base, InstructionSet::baseline);
  for (InstructionSet set : sets) {
    PairGeometry g;
    std::vector<double> depth;
    summation_depth(s.p, s.list, *s.kernel, a, g, depth, set);
    least_squares_gradient_weights(s.p, a, s.H, 3, g, set);
    EXPECT_TRUE(same_bits(depth, base_depth)) << name(set);
    EXPECT_TRUE(same_bits(g.index, base.index)) << name(set);
    EXPECT_TRUE(same_bits(g.w, base.w)) << name(set);
    EXPECT_TRUE(same_bits(g.cos_angle, base.cos_angle)) << name(set);
    EXPECT_TRUE(same_bits(g.dw_over_sin, base.dw_over_sin)) << name(set);
    EXPECT_TRUE(same_bits(g.gx, base.gx) && same_bits(g.gy, base.gy) && same_bits(g.gz, base.gz)) << name(set);
  }
}

TEST(InstructionSets, BatchedFitIsTheOneParticleFit) {
  // The default support (2 H, ~27 pairs): every cubic fit is determined.
  // The two fits sum the same terms in another order; their difference is
  // round-off amplified by the normal matrix's condition (measured 7e-15 of
  // the particle's largest weight).
  const Arrangement s = disordered_set(2562, 2.0);
  PairGeometry g;
  std::vector<double> depth;
  summation_depth(s.p, s.list, *s.kernel, a, g, depth);
  least_squares_gradient_weights(s.p, a, s.H, 3, g);
  int fallbacks = 0;
  const double difference = batched_against_one_particle(s, g, 0, 1000, fallbacks);
  std::printf("relative difference %.2e, %d fallbacks\n", difference, fallbacks);
  EXPECT_LT(difference, 1e-12);
  EXPECT_EQ(fallbacks, 0);
  EXPECT_EQ(g.fit_fallbacks, 0u);
}

TEST(InstructionSets, BatchedFitFallsBackAsTheOneParticleFit) {
  // A support of 1.2 H leaves many particles fewer than the cubic's 9
  // samples: their batched fit fails and the one-particle fit of a lower
  // degree takes over.
  const Arrangement s = disordered_set(2562, 1.2);
  PairGeometry g;
  std::vector<double> depth;
  summation_depth(s.p, s.list, *s.kernel, a, g, depth);
  least_squares_gradient_weights(s.p, a, s.H, 3, g);
  // Fewer than 9 pairs: no cubic fit, so the same one-particle fits of a
  // lower degree in both.
  int few = 0;
  const double below = batched_against_one_particle(s, g, 0, 8, few);
  // 12 pairs or more: the cubic fit is determined with samples to spare and
  // the two agree to round-off times the condition (measured 1.2e-11).
  // Between 9 and 11 the fit is nearly an interpolation, its condition
  // near the 1e-12 limit: there the order of the sums decides whether a
  // fit is accepted (one particle of 2562 here) and how its weights round
  // (6e-7), so those particles are not compared.
  int many = 0;
  const double above = batched_against_one_particle(s, g, 12, 1000, many);
  std::printf("relative difference %.2e below 9 pairs (%d fallbacks), %.2e from 12 (%d); %zu in all\n", below,
              few, above, many, g.fit_fallbacks);
  EXPECT_GT(few, 100); // the test needs fallbacks to test them
  EXPECT_LT(below, 1e-12);
  EXPECT_LT(above, 1e-9);
  EXPECT_GE(g.fit_fallbacks, static_cast<std::size_t>(few + many));
}

TEST(LaplacianWeights, LeaveTheGradientWeightsAndAreTheSameInOneSweepAndOnEverySet) {
  // The Laplacian weights of --diffusion come from the gradient's fits
  // solved again: asking for them must leave g_ij and the fallbacks to the
  // bit (a run with diffusion differs from one without by its diffusion
  // alone), the sweep's must be the two passes' and every instruction set's
  // the baseline's, to the bit. Without them nothing is stored. Support 2 H
  // and 1.2 H (fallbacks, whose weights come from the one-particle fit).
  for (double support : {2.0, 1.2}) {
    const Arrangement s = disordered_set(2562, support);
    PairGeometry plain, two, one;
    pair_weights(s.p, s.list, *s.kernel, a, plain);
    two = plain;
    least_squares_gradient_weights(s.p, a, s.H, 3, plain);
    least_squares_gradient_weights(s.p, a, s.H, 3, two, true);
    pair_and_gradient_weights(s.p, s.list, *s.kernel, a, s.H, 3, one, nullptr, true);
    EXPECT_TRUE(plain.lap.empty());
    ASSERT_EQ(two.lap.size(), two.pairs());
    for (const PairGeometry* g : {&two, &one}) {
      EXPECT_TRUE(same_bits(g->gx, plain.gx) && same_bits(g->gy, plain.gy) && same_bits(g->gz, plain.gz))
          << support;
      EXPECT_EQ(g->fit_fallbacks, plain.fit_fallbacks) << support;
    }
    EXPECT_TRUE(same_bits(one.lap, two.lap)) << support;
    std::size_t nonzero = 0;
    for (double x : two.lap) nonzero += x != 0;
    EXPECT_GT(nonzero, two.pairs() / 2) << support;
    if (support < 2) {
      EXPECT_GT(two.fit_fallbacks, 100u); // the fallbacks are tested
    }
    for (InstructionSet set : available_instruction_sets()) {
      PairGeometry g;
      pair_weights(s.p, s.list, *s.kernel, a, g, set);
      least_squares_gradient_weights(s.p, a, s.H, 3, g, set, true);
      EXPECT_TRUE(same_bits(g.lap, two.lap)) << name(set) << " " << support;
    }
  }
}

TEST(PairWeights, AreTheDepthPassPairsAndCompleteToItsGeometry) {
  // pair_weights() leaves out c_ij, q_ij and the depth sum; the pairs and
  // W_ij, and after complete_pair_geometry() c_ij and q_ij, must be
  // summation_depth()'s to the bit (the default scheme's steps use the short
  // form, its outputs and diagnostics the full one). N = 642 too: its
  // farthest pairs are beyond the chord series' range (the asin branch).
  for (std::size_t n : {642, 2562}) {
    const Arrangement s = disordered_set(n, 2.0);
    PairGeometry full, part;
    std::vector<double> depth;
    summation_depth(s.p, s.list, *s.kernel, a, full, depth);
    pair_weights(s.p, s.list, *s.kernel, a, part);
    EXPECT_TRUE(full.complete());
    EXPECT_FALSE(part.complete());
    EXPECT_TRUE(same_bits(part.start, full.start) && same_bits(part.index, full.index)) << n;
    EXPECT_TRUE(same_bits(part.w, full.w)) << n;
    complete_pair_geometry(s.p, *s.kernel, a, part);
    EXPECT_TRUE(part.complete());
    EXPECT_TRUE(same_bits(part.cos_angle, full.cos_angle)) << n;
    EXPECT_TRUE(same_bits(part.dw_over_sin, full.dw_over_sin)) << n;
  }
}

TEST(PairWeights, WithTheGradientWeightsInOneSweepAreTheTwoPasses) {
  // pair_and_gradient_weights() runs pair_weights() and the fit chunk by
  // chunk (256 particles): the pairs, W_ij, g_ij and the fallback count must
  // be the two passes' to the bit. N = 2562 with a support of 2 H (eleven
  // chunks, the last of two particles) and of 1.2 H (many fits falling back
  // to a lower degree, so that the fallbacks' weights are placed too). With
  // a divergence asked for, the sweep's (chunk by chunk, and again for the
  // particles that fell back) must be surface_divergence()'s over the two
  // passes' weights, to the bit.
  for (double support : {2.0, 1.2}) {
    Arrangement s = disordered_set(2562, support);
    for (std::size_t i = 0; i < s.p.size(); ++i) {
      // A solid-body rotation about a tilted axis (no divergence) plus the
      // tangent part of an x-directed flow growing with z x (one), so that
      // the divergences are not round-off about zero.
      const Vec3 X = s.p.position(i) / a, U = Vec3(0.3, -0.2, 1.0).cross(X) * 20.0 + Vec3(X.z() * X.x(), 0, 0) * 5.0;
      s.p.set_velocity(i, tangent_part(U, X));
    }
    PairGeometry two, one;
    pair_weights(s.p, s.list, *s.kernel, a, two);
    least_squares_gradient_weights(s.p, a, s.H, 3, two);
    std::vector<double> divergence, swept_divergence;
    surface_divergence(s.p, two, divergence);
    pair_and_gradient_weights(s.p, s.list, *s.kernel, a, s.H, 3, one, &swept_divergence);
    EXPECT_TRUE(same_bits(swept_divergence, divergence)) << support;
    // The flow's divergence is of order 5 m/s / a = 8e-7 1/s; the rotation's
    // round-off about 1e-20.
    std::size_t diverging = 0;
    for (double d : divergence) diverging += std::abs(d) > 1e-9;
    EXPECT_GT(diverging, s.p.owned / 2) << support;
    EXPECT_TRUE(same_bits(one.start, two.start) && same_bits(one.index, two.index)) << support;
    EXPECT_TRUE(same_bits(one.w, two.w)) << support;
    EXPECT_TRUE(same_bits(one.gx, two.gx) && same_bits(one.gy, two.gy) && same_bits(one.gz, two.gz)) << support;
    EXPECT_EQ(one.fit_fallbacks, two.fit_fallbacks) << support;
    if (support < 2) {
      EXPECT_GT(two.fit_fallbacks, 100u); // the fallbacks are tested
    }
  }
}

namespace {
// Largest difference between MlsReconstruction's batched weights and those
// of LocalPolynomialFit<2, true> on the same neighbourhood (the search's
// order), relative to the query's largest weight, over queries with at
// least 'fewest' neighbours; counts the queries whose quadratic fit is not
// determined in the one-query fit.
double mls_against_one_query(const std::vector<Vec3>& points, const SphericalKernel& kernel, double H,
                             const std::vector<Vec3>& queries, std::size_t fewest, int& undetermined) {
  const MlsReconstruction mls(points, kernel, a, H, 2);
  const NeighbourGrid grid(points, kernel.support() / a);
  double worst = 0;
  FitWorkspace workspace;
  mls.weights_at(queries, [&](std::size_t q, const std::vector<std::uint32_t>& index,
                              const std::vector<double>& weight) {
    const TangentFrame frame(queries[q]);
    std::vector<std::uint32_t> near;
    std::vector<double> w, xi, eta;
    grid.for_each_within(queries[q], kernel.support() / a, [&](std::size_t j) {
      const Vec3 d = points[j] - queries[q];
      const double wj = kernel.value(a * central_angle_from_chord(d.norm()));
      if (!(wj > 0)) return;
      near.push_back(static_cast<std::uint32_t>(j));
      w.push_back(wj);
      xi.push_back(d.dot(frame.e1) * a / H);
      eta.push_back(d.dot(frame.e2) * a / H);
    });
    EXPECT_EQ(index, near);
    std::vector<double> reference(near.size());
    LocalPolynomialFit<2, true> fit(workspace);
    if (!fit.fit(near.size(), xi.data(), eta.data(), w.data())) {
      ++undetermined;
      return;
    }
    fit.sample_weights(fit.constant_term(), reference.data());
    if (near.size() < fewest) return;
    double difference = 0, largest = 0;
    for (std::size_t k = 0; k < near.size(); ++k) {
      difference = std::max(difference, std::abs(weight[k] - reference[k]));
      largest = std::max(largest, std::abs(reference[k]));
    }
    worst = std::max(worst, difference / largest);
  });
  return worst;
}

std::vector<Vec3> random_unit_vectors(std::size_t n) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  std::vector<Vec3> v(n);
  for (auto& x : v) x = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
  return v;
}
} // namespace

TEST(MlsBatch, WeightsAreTheOneQueryFit) {
  // The remap's reconstruction (quadratic with its constant, support 2 H,
  // ~27 neighbours) at 2000 random points of a disordered set of 2562: the
  // batched weights are the one-query fit's to round-off times the normal
  // matrix's condition (measured 3.2e-15 of the largest weight).
  const Arrangement s = disordered_set(2562, 2.0);
  std::vector<Vec3> points(s.p.owned);
  for (std::size_t i = 0; i < s.p.owned; ++i) points[i] = s.p.position(i) / a;
  int undetermined = 0;
  const double difference = mls_against_one_query(points, *s.kernel, s.H, random_unit_vectors(2000), 0, undetermined);
  std::printf("relative difference %.2e, %d undetermined\n", difference, undetermined);
  EXPECT_LT(difference, 1e-12);
  EXPECT_EQ(undetermined, 0);
}

TEST(MlsBatch, FallsBackWhereTheFitIsNotDetermined) {
  // A support of 0.9 H: about 6 neighbours per query, often fewer than the
  // quadratic's 6 terms. The batched reconstruction must fall back (the
  // count) and, where the fit is determined with samples to spare (9 or
  // more), agree with the one-query fit (measured 8e-14) and keep the
  // weights' sum at 1 (measured 1.7e-13). With fewer samples the fit is
  // nearly an interpolation, its condition near the 1e-12 limit (sums off
  // 1 by 2.5e-8 were seen), as for the gradient fit.
  const Arrangement s = disordered_set(2562, 0.9);
  std::vector<Vec3> points(s.p.owned);
  for (std::size_t i = 0; i < s.p.owned; ++i) points[i] = s.p.position(i) / a;
  const MlsReconstruction mls(points, *s.kernel, a, s.H, 2);
  const auto queries = random_unit_vectors(2000);
  std::size_t empty = 0;
  double sum_error = 0; // |sum of the weights - 1| (the constant is in every basis, Shepard's too)
  mls.weights_at(queries, [&](std::size_t, const std::vector<std::uint32_t>& index, const std::vector<double>& w) {
    if (index.empty()) {
      ++empty;
      return;
    }
    double total = 0;
    for (double x : w) total += x;
    if (index.size() >= 9) sum_error = std::max(sum_error, std::abs(total - 1.0));
  });
  int undetermined = 0;
  const double difference = mls_against_one_query(points, *s.kernel, s.H, queries, 9, undetermined);
  std::printf("relative difference %.2e and weights' sum - 1 %.2e from 9 neighbours; %d undetermined, %zu "
              "fallbacks, %zu empty\n",
              difference, sum_error, undetermined, mls.fallbacks(), empty);
  EXPECT_LT(sum_error, 1e-12);
  EXPECT_GT(undetermined, 100); // the test needs fallbacks to test them
  EXPECT_EQ(mls.fallbacks(), static_cast<std::size_t>(undetermined) - empty);
  EXPECT_LT(difference, 1e-9);
}
