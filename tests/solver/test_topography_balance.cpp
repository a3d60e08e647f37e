// A lake at rest over the W5 mountain stays at rest: the topography term
// uses the same pair operator as the depth gradient, so a flat free surface
// h + hs exerts no force (the well-balanced property).
#include "cases/registry.hpp"
#include "solver/simulation/simulation.hpp"

#include <gtest/gtest.h>
#include <cstdio>

using namespace sphsw;

namespace {

// W5's mountain under a flat free surface at 5960 m, no wind, no rotation.
CatalogEntry lake_entry() {
  CatalogEntry e;
  e.id = "LAKE";
  e.title = "lake at rest over the W5 mountain";
  e.source = "test";
  e.terms = {true, false, true};
  e.days = 1;
  e.output_days = {1};
  return e;
}

class LakeAtRest final : public Case {
public:
  LakeAtRest() : Case(lake_entry(), {}), mountain_(make_case("W5", {})) {}
  Vec3 rotation_vector() const override { return Vec3::Zero(); }
  double topography(const Vec3& X) const override { return mountain_->topography(X); }
  double depth(const Vec3& X) const override { return 5960.0 - topography(X); }
  Vec3 velocity(const Vec3&) const override { return Vec3::Zero(); }

private:
  std::unique_ptr<Case> mountain_;
};

double max_speed_after(int steps, const SchemeOptions& scheme) {
  const LakeAtRest c;
  SimulationSettings s;
  s.particles = 2562;
  s.scheme = scheme;
  Simulation sim(c, s);
  sim.initialise();
  for (int k = 0; k < steps; ++k) sim.step(sim.stable_time_step());
  double fastest = 0;
  for (std::size_t i = 0; i < sim.particles().owned; ++i)
    fastest = std::max(fastest, sim.particles().velocity(i).norm());
  return fastest;
}

} // namespace

TEST(TopographyBalance, CorrectedFormKeepsTheLakeAtRest) {
  // The fitted masses make h_i + hs_i = 5960 m at every particle to the mass
  // fit's 1e-14; the corrected gradient differences h + hs, so the force is
  // round-off. Measured max speed after 50 steps: 1.7e-12 m/s. A real
  // imbalance of even 1e-6 of the cone's slope force (g * 2000 m / 2200 km)
  // would reach 1e-5 m/s in 50 steps of ~400 s; the bound 1e-9 m/s sits
  // between the two.
  EXPECT_LT(max_speed_after(50, summation_sph_scheme(PressureGradient::corrected)), 1e-9);
}

TEST(TopographyBalance, SymmetricFormStaysNearRest) {
  // The symmetric form differentiates the summation depth as a sum (the
  // exact gradient of the kernel-smoothed depth) and hs as a difference; the
  // two do not cancel over the cone's kinks, so the lake is not exactly at
  // rest: measured max speed after 50 steps 1.32 m/s at N = 2562, against
  // W5's 20 m/s wind. The bound is twice that, so it cannot get worse
  // unnoticed.
  EXPECT_LT(max_speed_after(50, summation_sph_scheme(PressureGradient::symmetric)), 2.7);
}

TEST(TopographyBalance, DefaultSchemeKeepsTheLakeAtRest) {
  // The carried depth starts exact (h_i = 5960 m - hs_i), the least-squares
  // gradient of the constant h + hs is round-off, and the remaps rebuild the
  // free surface h + hs (remapping.hpp), which stays constant.
  const double v = max_speed_after(50, SchemeOptions{});
  std::printf("default scheme: max speed after 50 steps %.3e m/s\n", v);
  EXPECT_LT(v, 1e-9); // the bound of the corrected form above, for the same reason
}
