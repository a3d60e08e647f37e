// Conservation over 100 steps: mass, the sphere constraint, and angular
// momentum with Omega = 0 and hs = 0.
#include "cases/registry.hpp"
#include "solver/simulation.hpp"

#include <gtest/gtest.h>

using namespace sphsw;

namespace {

// W6's fields (a flow with shear and divergence once it evolves) in a
// non-rotating frame, so that angular momentum is an invariant.
CatalogEntry non_rotating_entry() {
  CatalogEntry e;
  e.id = "W6-NONROTATING";
  e.title = "W6 fields, Omega = 0";
  e.source = "test";
  e.terms = {true, false, false};
  e.days = 1;
  e.output_days = {1};
  return e;
}

class NonRotating final : public Case {
public:
  NonRotating() : Case(non_rotating_entry(), {}), base_(make_case("W6", {})) {}
  Vec3 rotation_vector() const override { return Vec3::Zero(); }
  double depth(const Vec3& X) const override { return base_->depth(X); }
  Vec3 velocity(const Vec3& X) const override { return base_->velocity(X); }

private:
  std::unique_ptr<Case> base_;
};

struct Drifts {
  double mass = 0, radius = 0, tangency = 0, angular_momentum = 0;
};

Drifts run_100_steps(const Case& c, SchemeOptions scheme) {
  SimulationSettings s;
  s.particles = 2562;
  s.scheme = scheme;
  Simulation sim(c, s);
  sim.initialise();
  const DiagnosticRecord d0 = sim.diagnostics();
  Drifts out;
  for (int k = 0; k < 100; ++k) {
    sim.step(sim.stable_time_step());
    const Particles& p = sim.particles();
    for (std::size_t i = 0; i < p.owned; ++i) {
      const Vec3 X = p.position(i), U = p.velocity(i);
      out.radius = std::max(out.radius, std::abs(X.norm() / earth::radius - 1));
      if (U.norm() > 0) out.tangency = std::max(out.tangency, std::abs(X.dot(U)) / (X.norm() * U.norm()));
    }
  }
  const DiagnosticRecord d1 = sim.diagnostics();
  out.mass = std::abs(d1.mass - d0.mass) / d0.mass;
  // Relative to the magnitude of the angular momentum carried by the flow.
  double scale = 0;
  for (std::size_t i = 0; i < sim.particles().owned; ++i)
    scale += sim.particles().m[i] * sim.particles().position(i).norm() * sim.particles().velocity(i).norm();
  out.angular_momentum = (d1.angular_momentum - d0.angular_momentum).norm() / scale;
  return out;
}

} // namespace

TEST(Conservation, SymmetricFormWithDissipationKeepsEverything) {
  const NonRotating c;
  SchemeOptions scheme;
  scheme.gradient = PressureGradient::symmetric;
  scheme.viscosity_alpha = 1.0; // dissipation included, with its default switch
  scheme.viscosity_beta = 2.0;
  const Drifts d = run_100_steps(c, scheme);
  // Masses are constant numbers: the sum of 2562 of them in a fixed order.
  EXPECT_LE(d.mass, 1e-14);
  // Each drift renormalises X and projects u: a few ulp.
  EXPECT_LE(d.radius, 1e-15);
  EXPECT_LE(d.tangency, 1e-14);
  // Pair forces are equal and opposite along great circles, and the drift
  // keeps each X x u: only round-off of 100 steps of 2562 * 28 pair sums.
  EXPECT_LE(d.angular_momentum, 1e-12);
}

TEST(Conservation, CorrectedFormDriftIsBounded) {
  const NonRotating c;
  SchemeOptions scheme; // the default: corrected gradient, switched viscosity
  const Drifts d = run_100_steps(c, scheme);
  EXPECT_LE(d.mass, 1e-14);
  EXPECT_LE(d.radius, 1e-15);
  EXPECT_LE(d.tangency, 1e-14);
  // L_i bends the pair force off the great circle, so angular momentum is
  // not an invariant. Without rotation W6's depth is far from balance and
  // drives strong gravity waves, so the torque error is large here: 100
  // steps of the default scheme changed the angular momentum by 1.545e-2 of
  // sum m |X||u| (measured, N = 2562). The bound is twice that, so a change
  // that makes the scheme less conservative is caught.
  EXPECT_LE(d.angular_momentum, 3.1e-2);
  EXPECT_GT(d.angular_momentum, 1e-12); // it really is non-conservative
}
