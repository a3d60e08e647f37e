// Steady states the model must hold: W2 (exactly representable at any T
// >= 2, so the error is round-off) and the balanced Galewsky jet; mass to
// round-off in every run.
#include "reference/spectral/spectral_model.hpp"
#include "tests/support/validate_score.hpp"
#include "cases/registry.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace sphsw::spectral {
namespace {

using test_support::one_degree;

// l2 of the depth and the wind against the case's exact state at t, by the
// validation layer.
test_support::Scores exact_errors(const SynthesisedFields& f, const Case& c, double t = 0) {
  return test_support::score_against_exact(f.depth, f.east, f.north, c, t);
}

class SteadyW2 : public ::testing::TestWithParam<double> {};

// Issue 5: W2 at alpha = 0 and pi/4, T42, 5 days: l2(h) <= 1e-10.
TEST_P(SteadyW2, HoldsToRoundOffForFiveDaysAtT42) {
  CaseOptions o;
  o.alpha = GetParam();
  const auto w2 = make_case("W2", o);
  SpectralModel model(*w2, {42, 1440.0, default_dissipation(*w2, 42), {}});
  const double m0 = model.current_invariants().mass;
  model.advance_to(5 * earth::day);
  const SynthesisedFields f = model.synthesise(one_degree());
  const auto [eh, ev] = exact_errors(f, *w2);
  RecordProperty("l2_h", std::to_string(eh));
  EXPECT_LE(eh, 1e-10);
  EXPECT_LE(ev, 1e-10);
  EXPECT_NEAR(model.current_invariants().mass / m0, 1.0, 1e-13);
}

INSTANTIATE_TEST_SUITE_P(Alpha, SteadyW2, ::testing::Values(0.0, std::numbers::pi / 4));

TEST(SteadyW2RK4, HoldsToRoundOffForFiveDaysAtT42) {
  CaseOptions o;
  o.alpha = std::numbers::pi / 4;
  const auto w2 = make_case("W2", o);
  SpectralModel model(*w2, {42, 900.0, Dissipation::none(), {}, TimeScheme::lawson_rk4});
  model.advance_to(5 * earth::day);
  const SynthesisedFields f = model.synthesise(one_degree());
  EXPECT_LE(exact_errors(f, *w2).l2_h, 1e-10);
}

// del^4 damping at T42 (5e15 m^4/s) on W2: the l = 2 part of h decays at
// nu4 (6/a^2)^2 = 1.1e-10 /s, 4.7e-5 over 5 days, about 1e-5 of h; mass
// (l = 0) is untouched.
TEST(SteadyW2RK4, HyperdiffusionBarelyTouchesTheLargeScales) {
  const auto w2 = make_case("W2", {});
  SpectralModel model(*w2, {42, 900.0, Dissipation::hyperdiffusion(5e15), {}, TimeScheme::lawson_rk4});
  const double m0 = model.current_invariants().mass;
  model.advance_to(5 * earth::day);
  const SynthesisedFields f = model.synthesise(one_degree());
  EXPECT_LE(exact_errors(f, *w2).l2_h, 2e-5);
  EXPECT_NEAR(model.current_invariants().mass / m0, 1.0, 1e-13);
}

TEST(MassConservation, W5OverTheMountainToRoundOff) {
  const auto w5 = make_case("W5", {});
  SpectralModel model(*w5, {42, 900.0, default_dissipation(*w5, 42), {}});
  const Invariants start = model.current_invariants();
  model.advance_to(3 * earth::day);
  const Invariants end = model.current_invariants();
  EXPECT_NEAR(end.mass / start.mass, 1.0, 1e-13);
  // Energy and potential enstrophy are not conserved by the scheme (and are
  // dissipated by the del^4 term), but only slightly over three days.
  EXPECT_LT(std::abs(end.energy / start.energy - 1.0), 1e-4);
  EXPECT_LT(std::abs(end.potential_enstrophy / start.potential_enstrophy - 1.0), 1e-3);
}

// The unperturbed Galewsky jet is balanced: with no dissipation its error
// after one day at T85 is set by the truncation of the sharp jet edges.
TEST(BalancedJet, StaysSteadyWithoutDissipation) {
  CaseOptions o;
  o.perturbed = false;
  const auto gal = make_case("GAL", o);
  SpectralModel model(*gal, {85, 300.0, Dissipation::none(), {}});
  model.advance_to(earth::day);
  const SynthesisedFields f = model.synthesise(one_degree());
  const auto [eh, ev] = exact_errors(f, *gal);
  RecordProperty("l2_h", std::to_string(eh));
  EXPECT_LT(eh, 1e-6);
  EXPECT_LT(ev, 1e-4);
}

} // namespace
} // namespace sphsw::spectral
