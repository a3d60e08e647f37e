// The time-truncation error of the semi-implicit leapfrog, measured on the
// time-dependent exact LSB solution: halving dt must divide the error by
// about four (second order). Issue 5 asks for T63 over 5 days; the long
// table is in convergence_study.py, this is the quick version (T42, 1 day).
#include "reference/spectral/spectral_model.hpp"
#include "tests/support/validate_score.hpp"
#include "cases/registry.hpp"

#include <gtest/gtest.h>

namespace sphsw::spectral {
namespace {

double lsb_depth_error(double dt, TimeFilter filter = {},
                       TimeScheme scheme = TimeScheme::semi_implicit_leapfrog) {
  const auto lsb = make_case("LSB", {});
  SpectralModel model(*lsb, {42, dt, Dissipation::none(), filter, scheme});
  model.advance_to(earth::day);
  const SynthesisedFields f = model.synthesise(test_support::one_degree());
  return test_support::score_against_exact(f.depth, f.east, f.north, *lsb, earth::day).l2_h;
}

TEST(TimeConvergence, SemiImplicitLeapfrogIsSecondOrderOnLSB) {
  const double e1 = lsb_depth_error(1200), e2 = lsb_depth_error(600), e3 = lsb_depth_error(300);
  RecordProperty("errors", std::to_string(e1) + " " + std::to_string(e2) + " " + std::to_string(e3));
  EXPECT_NEAR(e1 / e2, 4.0, 0.6);
  EXPECT_NEAR(e2 / e3, 4.0, 0.6);
  EXPECT_LT(e3, 2e-5);
}

TEST(TimeConvergence, LawsonRK4IsFourthOrderOnLSB) {
  const double e1 = lsb_depth_error(900, {}, TimeScheme::lawson_rk4);
  const double e2 = lsb_depth_error(450, {}, TimeScheme::lawson_rk4);
  RecordProperty("errors", std::to_string(e1) + " " + std::to_string(e2));
  EXPECT_NEAR(e1 / e2, 16.0, 3.0);
  EXPECT_LT(e2, 1e-8);
}

// The classical Robert-Asselin filter costs an order; Williams' alpha = 0.53
// keeps the error close to the unfiltered one.
TEST(TimeConvergence, WilliamsFilterKeepsAccuracyRobertAsselinDoesNot) {
  const double plain = lsb_depth_error(600);
  const double ra = lsb_depth_error(600, {0.05, 1.0});
  const double raw = lsb_depth_error(600, {0.05, 0.53});
  RecordProperty("errors", std::to_string(plain) + " " + std::to_string(ra) + " " + std::to_string(raw));
  EXPECT_GT(ra, 2 * plain);
  EXPECT_LT(raw, ra);
}

} // namespace
} // namespace sphsw::spectral
