// The case formulas checked against the model's equations, independently
// of docs/user/cases.md: an exact solution must make the model's tendencies
// equal its time derivative, and GAL's h0 must give a 10 km mean depth.
#include "cases/registry.hpp"
#include "reference/spectral/shallow_water_dynamics.hpp"
#include "reference/spectral/initial_state.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace sphsw::spectral {
namespace {

double max_abs(const Coefficients& c) {
  double m = 0;
  for (const auto& x : c) m = std::max(m, std::abs(x));
  return m;
}

// d/dt of the analysed exact state, centred difference, against the
// model's tendency at t: LSB's fields are of degree <= 2, so T10 holds them
// exactly and the only error is the difference quotient's O(eps^2).
TEST(CaseResiduals, LaeuterSolidBodySolutionSatisfiesTheEquations) {
  const auto lsb = make_case("LSB", {});
  const Truncation t(10);
  const HarmonicTransform tr(t, RingGrid::alias_free_gaussian(10), earth::radius);
  const double t0 = 0.37 * earth::day, eps = 20.0;
  SpectralCase now = exact_state(*lsb, tr, t0);
  const SpectralCase plus = exact_state(*lsb, tr, t0 + eps), minus = exact_state(*lsb, tr, t0 - eps);
  ShallowWaterDynamics dynamics(tr, lsb->rotation_vector(), now.surface_geopotential);
  ModelState rate = ModelState::zeros(t);
  dynamics.tendency(now.state, rate);
  // Each residual relative to the size of the field's change: zeta and Phi
  // turn with the axis at rate Omega; delta stays zero, so its scale is
  // that of zeta's rate.
  auto check = [&](const Coefficients& r, const Coefficients& p, const Coefficients& m, double scale,
                   const char* what) {
    Coefficients diff(r.size());
    for (std::size_t i = 0; i < r.size(); ++i) diff[i] = r[i] - (p[i] - m[i]) / (2 * eps);
    EXPECT_LT(max_abs(diff), 1e-6 * scale) << what;
  };
  const double zeta_rate = max_abs(rate.vorticity);
  ASSERT_GT(zeta_rate, 0.0);
  check(rate.vorticity, plus.state.vorticity, minus.state.vorticity, zeta_rate, "vorticity");
  check(rate.divergence, plus.state.divergence, minus.state.divergence, zeta_rate, "divergence");
  check(rate.geopotential, plus.state.geopotential, minus.state.geopotential, max_abs(rate.geopotential),
        "geopotential");
}

// W2 with a tilted axis is steady: every tendency vanishes to round-off.
TEST(CaseResiduals, TiltedSteadyZonalFlowHasZeroTendency) {
  CaseOptions o;
  o.alpha = 0.05;
  const auto w2 = make_case("W2", o);
  const Truncation t(10);
  const HarmonicTransform tr(t, RingGrid::alias_free_gaussian(10), earth::radius);
  SpectralCase s = initial_state(*w2, tr);
  ShallowWaterDynamics dynamics(tr, w2->rotation_vector(), s.surface_geopotential);
  ModelState rate = ModelState::zeros(t);
  dynamics.tendency(s.state, rate);
  EXPECT_LT(max_abs(rate.vorticity), 1e-12 * max_abs(s.state.vorticity) * earth::rotation_rate);
  EXPECT_LT(max_abs(rate.geopotential), 1e-12 * max_abs(s.state.geopotential) * earth::rotation_rate);
  EXPECT_LT(max_abs(rate.divergence), 1e-12 * max_abs(s.state.vorticity) * earth::rotation_rate);
}

double global_mean_depth(const Case& c) {
  const RingGrid g = RingGrid::gaussian(512, 4);
  double sum = 0, area = 0;
  for (std::size_t j = 0; j < g.nrings(); ++j)
    for (std::size_t i = 0; i < g.nlon; ++i) {
      const double lat = g.latitude[j], lon = g.longitude(i);
      const Vec3 X = earth::radius * Vec3(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
      sum += g.weight[g.index(j, i)] * c.depth(X);
      area += g.weight[g.index(j, i)];
    }
  return sum / area;
}

TEST(CaseDefinitions, GalewskyJetHasMeanDepthTenKilometres) {
  CaseOptions o;
  o.perturbed = false;
  const auto gal = make_case("GAL", o);
  EXPECT_NEAR(global_mean_depth(*gal), 10000.0, 1e-7);
  EXPECT_EQ(gal->parameters().at("perturbed"), 0.0);
  EXPECT_TRUE(gal->has_exact_solution());
}

TEST(CaseDefinitions, GalewskyPerturbationPeaksAtItsCentre) {
  CaseOptions o;
  o.perturbed = false;
  const auto jet = make_case("GAL", o);
  o.perturbed = true;
  const auto bump = make_case("GAL", o);
  const double th2 = std::numbers::pi / 4;
  const Vec3 centre = earth::radius * Vec3(std::cos(th2), 0.0, std::sin(th2));
  EXPECT_NEAR(bump->depth(centre) - jet->depth(centre), 120.0 * std::cos(th2), 1e-9);
  // la is taken in (-pi, pi): the bump is symmetric about la = 0.
  const double la = 0.2;
  const Vec3 east = earth::radius * Vec3(std::cos(th2) * std::cos(la), std::cos(th2) * std::sin(la), std::sin(th2));
  const Vec3 west = earth::radius * Vec3(std::cos(th2) * std::cos(-la), std::cos(th2) * std::sin(-la), std::sin(th2));
  EXPECT_NEAR(bump->depth(east), bump->depth(west), 1e-9);
  EXPECT_FALSE(bump->has_exact_solution());
}

} // namespace
} // namespace sphsw::spectral
