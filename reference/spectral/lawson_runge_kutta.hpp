// Classical fourth-order Runge-Kutta in integrating-factor form (Lawson
// 1967): the dissipation D (diagonal in spectral space, see dissipation.hpp)
// is integrated exactly by E(s) = exp(-s D) and RK4 takes the rest,
//
//   k1 = N(u)
//   k2 = N(E(h/2) (u + (h/2) k1))
//   k3 = N(E(h/2) u + (h/2) k2)
//   k4 = N(E(h) u + h E(h/2) k3)
//   u+ = E(h) u + (h/6) (E(h) k1 + 2 E(h/2) (k2 + k3) + k4),
//
// N the full explicit tendency of shallow_water_dynamics.hpp. Fourth order
// for all terms, gravity waves included: the semi-implicit leapfrog slows a
// gravity wave of frequency w by about (w dt)^2 / 3, which for the waves
// that W5's mountain and W6's imbalance excite is the largest time error of
// a reference run; here it is O((w dt)^4). Explicit, so dt is bounded by
// the fastest gravity wave, about 2.8 a / ((c + U) T). Four transforms of
// the tendency per step instead of one.
#pragma once

#include "reference/spectral/dissipation.hpp"
#include "reference/spectral/shallow_water_dynamics.hpp"
#include "reference/spectral/time_stepper.hpp"

namespace sphsw::spectral {

class LawsonRungeKutta final : public TimeStepper {
public:
  LawsonRungeKutta(ShallowWaterDynamics& dynamics, double dt, Dissipation dissipation);

  void start(const ModelState& initial) override;
  void step() override;
  const ModelState& current() const override { return u_; }
  long steps_taken() const override { return steps_; }

private:
  // x <- E(s) x for the state's three fields; 'shifted' adds Phi_s to the
  // geopotential first (the free surface is what is diffused) and removes
  // it after, which is right for states, not for tendencies.
  void damp(ModelState& x, double s, bool shifted) const;

  ShallowWaterDynamics& dynamics_;
  double dt_;
  Dissipation dissipation_;
  ModelState u_, stage_, k1_, k2_, k3_, k4_;
  long steps_ = 0;
};

} // namespace sphsw::spectral
