// The forcing path of the time integration (cases with [physics] forcing,
// W4): a fluid at rest with uniform depth h0 and a uniform depth source
// S(t) = S0 cos(w t) has the exact depth h0 + (S0 / w) sin(w t) and stays at
// rest (the pressure gradient of a uniform depth is zero). The continuity
// update with the source (simulation.cpp, step()) must reproduce it to
// second order in dt, and the masses m_i must follow h_i (the column's area
// V_i = m_i / h_i is changed by the divergence only, zero here).
#include "cases/case.hpp"
#include "solver/simulation/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace sphsw;

namespace {

constexpr double h0 = 1000.0, S0 = 1e-3, w = 2 * std::numbers::pi / earth::day;

CatalogEntry forced_entry() {
  CatalogEntry e;
  e.id = "FORCED-REST";
  e.title = "uniform depth at rest with a uniform oscillating depth source";
  e.source = "test";
  e.terms = {true, false, false, true};
  e.days = 1;
  e.output_days = {1};
  return e;
}

class ForcedRest final : public Case {
public:
  ForcedRest() : Case(forced_entry(), {}) {}
  Vec3 rotation_vector() const override { return Vec3::Zero(); }
  double depth(const Vec3&) const override { return h0; }
  Vec3 velocity(const Vec3&) const override { return Vec3::Zero(); }
  double depth_forcing(double t, const Vec3&) const override { return S0 * std::cos(w * t); }
};

struct Outcome {
  double depth_error = 0; // max |h_i - exact| [m]
  double mass_mismatch = 0; // |M / M0 - h_exact_discrete / h0|, relative
  double speed = 0;
};

Outcome run(int steps, double t_end) {
  const ForcedRest c;
  SimulationSettings s;
  s.particles = 642;
  Simulation sim(c, s);
  sim.initialise();
  const double mass0 = sim.diagnostics().mass;
  const double dt = t_end / steps;
  for (int k = 0; k < steps; ++k) sim.step(dt);
  const double exact = h0 + S0 / w * std::sin(w * t_end);
  Outcome o;
  const Particles& p = sim.particles();
  double mean_h = 0;
  for (std::size_t i = 0; i < p.owned; ++i) {
    o.depth_error = std::max(o.depth_error, std::abs(p.h[i] - exact));
    o.speed = std::max(o.speed, p.velocity(i).norm());
    mean_h += p.h[i] / static_cast<double>(p.owned);
  }
  o.mass_mismatch = std::abs(sim.diagnostics().mass / mass0 - mean_h / h0);
  return o;
}

} // namespace

TEST(Forcing, DepthSourceIsSecondOrderInTimeAndCarriesTheMass) {
  const double t_end = 0.3 * earth::day;
  const Outcome coarse = run(6, t_end), fine = run(12, t_end);
  std::printf("  depth error %.3e m (6 steps) -> %.3e m (12 steps), ratio %.2f; mass mismatch %.1e; speed %.1e m/s\n",
              coarse.depth_error, fine.depth_error, coarse.depth_error / fine.depth_error, fine.mass_mismatch,
              fine.speed);
  // The update is the trapezoid rule for int S dt: error (dt^2 / 12) S0 w t
  // ~ 0.2 m at 6 steps (dt = 4320 s, w dt = 0.31), far above round-off
  // (1e-12 h0); second order divides it by 4 when dt halves (3.5 allows
  // the next term, (w dt)^2 / 20 of it).
  EXPECT_GT(coarse.depth_error, 1e-3);
  EXPECT_GT(coarse.depth_error / fine.depth_error, 3.5);
  EXPECT_LT(coarse.depth_error / fine.depth_error, 4.5);
  // M = sum m_i and m_i = V_i h_i with V_i fixed: M / M0 = mean h / h0 to
  // round-off (a source added to h alone, or m alone, would miss by S0/w / h0
  // ~ 1e-2).
  EXPECT_LT(fine.mass_mismatch, 1e-12);
  // A uniform depth exerts no force: the fluid stays at rest up to the
  // round-off of the least-squares gradient of a constant.
  EXPECT_LT(fine.speed, 1e-9);
}
