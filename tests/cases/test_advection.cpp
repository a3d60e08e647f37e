// Advection-only runs (W1): particles follow the prescribed wind and carry
// their tracer; no SPH forces.
#include "cases/registry.hpp"
#include "solver/run/run_driver.hpp"
#include "solver/simulation/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace sphsw;

namespace {

void advance_to(Simulation& sim, double t_end) {
  while (sim.time() < t_end) {
    const double remaining = t_end - sim.time();
    const double n = std::ceil(remaining / sim.stable_time_step());
    const bool last = n <= 1;
    sim.step(last ? remaining : remaining / n, last);
    if (last) sim.set_time(t_end);
  }
}

} // namespace

TEST(Advection, ParticlesTurnRigidlyAndKeepTheirTracer) {
  CaseOptions o;
  o.alpha = std::numbers::pi / 2;
  const auto c = make_case("W1", o);
  SimulationSettings s;
  s.particles = 2562;
  Simulation sim(*c, s);
  const InitialisationReport init = sim.initialise();
  EXPECT_GT(init.mean_neighbours, 10.0);
  const Particles start = sim.particles();
  const double t_end = 3 * earth::day;
  advance_to(sim, t_end);
  const Particles& p = sim.particles();
  const Eigen::AngleAxisd turn(c->parameters().at("u0") / earth::radius * t_end,
                               Vec3(-std::sin(*o.alpha), 0, std::cos(*o.alpha)));
  double worst = 0, worst_radius = 0, worst_tangent = 0;
  double mass0 = 0, mass = 0;
  for (std::size_t i = 0; i < p.owned; ++i) {
    ASSERT_EQ(p.id[i], start.id[i]); // no reordering during the run
    worst = std::max(worst, (p.position(i) - turn * start.position(i)).norm() / earth::radius);
    worst_radius = std::max(worst_radius, std::abs(p.position(i).norm() / earth::radius - 1));
    worst_tangent = std::max(worst_tangent, std::abs(p.position(i).dot(p.velocity(i))) /
                                                (earth::radius * std::max(p.velocity(i).norm(), 1.0)));
    EXPECT_EQ(p.h[i], start.h[i]); // the tracer is carried, bit for bit
    mass0 += start.m[i];
    mass += p.m[i];
  }
  // RK4 on a rigid rotation: local error ~ (w dt)^5 / 120 with w dt ~ 0.04
  // rad at N = 2562 and cfl 0.4, 40 steps: ~ 4e-9 in total; 1e-7 of a.
  EXPECT_LT(worst, 1e-7);
  // Every stage is projected to |X| = a, so the radius holds to round-off;
  // the velocity is the wind at the new point, tangent to round-off.
  EXPECT_LT(worst_radius, 1e-14);
  EXPECT_LT(worst_tangent, 1e-14);
  EXPECT_EQ(mass, mass0); // the same masses, summed in the same order
}
