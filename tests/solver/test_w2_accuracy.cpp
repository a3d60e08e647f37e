// W2 (steady geostrophic flow) at N = 2562 for one day: the normalised
// l2(h) on the 1-degree grid against the exact solution, measured by the
// validation layer (tests/support/validate_score.hpp).
#include "solver/output/grid_interpolation.hpp"
#include "solver/file_contract/lat_lon_grid.hpp"
#include "cases/registry.hpp"
#include "solver/run/run_driver.hpp"
#include "solver/simulation/simulation.hpp"
#include "tests/support/validate_score.hpp"

#include <gtest/gtest.h>
#include <cstdio>
#include <numbers>

using namespace sphsw;

namespace {

double w2_l2_error_after_one_day(double alpha, const SchemeOptions& scheme) {
  CaseOptions o;
  o.alpha = alpha;
  const auto c = make_case("W2", o);
  SimulationSettings s;
  s.particles = 2562;
  s.scheme = scheme;
  Simulation sim(*c, s);
  sim.initialise();
  while (sim.time() < earth::day) {
    const double remaining = earth::day - sim.time();
    const double n = std::ceil(remaining / sim.stable_time_step());
    const bool last = n <= 1;
    sim.step(last ? remaining : remaining / n, last);
    if (last) sim.set_time(earth::day);
  }
  const GridFields f = interpolate_to_grid(sim.particles(), sim.vorticity(), sim.kernel(), earth::radius,
                                           test_support::one_degree(), sim.settings().scheme.output,
                                           sim.smoothing_length());
  return test_support::score_against_exact(f.h, f.u, f.v, *c, earth::day).l2_h;
}

} // namespace

// Measured l2(h) after one day at N = 2562 (eta 1.5, C2, summation scheme):
// 1.6308e-3 for alpha = 0 and 1.6307e-3 for alpha = pi/2. The error is
// SPH's consistency error plus the interpolation error of the output, both
// O(H^2) for the corrected form; it is deterministic for one build, and
// changes of round-off size between machines. The bound 2.0e-3, 1.25 times the
// larger value, fails if the scheme loses its convergent form: the
// symmetric form gives 2.2e-3 here.
TEST(W2Accuracy, SummationSchemeOneDayAtN2562AlongTheEquator) {
  EXPECT_LT(w2_l2_error_after_one_day(0.0, summation_sph_scheme()), 2.0e-3);
}

TEST(W2Accuracy, SummationSchemeOneDayAtN2562OverThePoles) {
  EXPECT_LT(w2_l2_error_after_one_day(std::numbers::pi / 2, summation_sph_scheme()), 2.0e-3);
}

// The default scheme (least-squares gradient, continuity depth, remap every
// 10 steps, MLS output): measured 1.79e-5 (alpha = 0) and 1.47e-5 (pi/2),
// 90 times below the summation scheme. The bound is twice the larger.
TEST(W2Accuracy, DefaultSchemeOneDayAtN2562) {
  for (double alpha : {0.0, std::numbers::pi / 2}) {
    const double e = w2_l2_error_after_one_day(alpha, SchemeOptions{});
    std::printf("default scheme, alpha %.4f: l2(h) %.4e\n", alpha, e);
    EXPECT_LT(e, 3.6e-5);
  }
}
