// Conservation over 100 steps: mass, the sphere constraint, and angular
// momentum with Omega = 0 and hs = 0.
#include "cases/registry.hpp"
#include "solver/simulation/simulation.hpp"

#include <gtest/gtest.h>
#include <cstdio>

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
  // The summation depth with the symmetric form (no remapping).
  SchemeOptions scheme = summation_sph_scheme(PressureGradient::symmetric);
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
  // The summation depth, corrected gradient, switched viscosity.
  SchemeOptions scheme = summation_sph_scheme();
  const Drifts d = run_100_steps(c, scheme);
  EXPECT_LE(d.mass, 1e-14);
  EXPECT_LE(d.radius, 1e-15);
  EXPECT_LE(d.tangency, 1e-14);
  // L_i bends the pair force off the great circle, so angular momentum is
  // not an invariant. Without rotation W6's depth is far from balance and
  // drives strong gravity waves, so the torque error is large here: 100
  // steps of this scheme changed the angular momentum by 1.545e-2 of
  // sum m |X||u| (measured, N = 2562). The bound is twice that, so a change
  // that makes the scheme less conservative is caught.
  EXPECT_LE(d.angular_momentum, 3.1e-2);
  EXPECT_GT(d.angular_momentum, 1e-12); // it really is non-conservative
}

TEST(Conservation, DefaultSchemeKeepsMassThroughItsRemaps) {
  // The default: continuity depth, least-squares gradient, a remap onto the
  // reference set every 10 steps (10 remaps in 100 steps).
  const NonRotating c;
  const Drifts d = run_100_steps(c, SchemeOptions{});
  std::printf("default scheme, 100 steps: mass %.2e, radius %.2e, tangency %.2e, angular momentum %.3e\n", d.mass,
              d.radius, d.tangency, d.angular_momentum);
  // Between remaps the masses are constant; each remap scales the new masses
  // to the old total (remapping.hpp), so only the round-off of 10 rescalings
  // and sums of 2562 terms is left: measured 8.9e-15. The bound 1e-13 is
  // 11 times that and 10 times tighter than the 1e-12 the scheme promises.
  EXPECT_LE(d.mass, 1e-13);
  EXPECT_LE(d.radius, 1e-15);
  EXPECT_LE(d.tangency, 1e-14);
  // Not an invariant of the least-squares force or of the remap: measured
  // 3.0e-4 of sum m |X||u| (a fiftieth of the corrected form's 1.5e-2
  // above); the bound is twice the measurement.
  EXPECT_LE(d.angular_momentum, 6e-4);
}
