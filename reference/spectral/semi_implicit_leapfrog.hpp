// Semi-implicit leapfrog time stepping (Robert, Henderson & Turnbull 1972;
// as in STSWM, Hack & Jakob 1992) with an optional Robert-Asselin-Williams
// time filter (Williams 2009, Mon. Wea. Rev. 137, 2538).
//
// The linear gravity-wave terms, +l(l+1)/a^2 Phi in the divergence equation
// and -Phi_bar delta in the geopotential equation (Phi_bar the global mean),
// are averaged over the levels n-1 and n+1 instead of taken at n; all else
// is explicit leapfrog. With Delta = 2 dt and L = l (l+1) / a^2:
//
//   delta+ = A + (Delta/2) L Phi+,    Phi+ = B - (Delta/2) Phi_bar delta+
//   A = delta- + Delta (R_delta - L Phi) + (Delta/2) L Phi-
//   B = Phi-   + Delta (R_Phi + Phi_bar delta) - (Delta/2) Phi_bar delta-
//
// (R the full tendencies at n), so that
//   delta+ (1 + (Delta/2)^2 L Phi_bar) = A + (Delta/2) L B,
// one scalar division per coefficient. The scheme is second order in dt
// and neutral for the gravity waves at any dt.
//
// The first step is the same formula with Delta = dt and level n-1 = n
// (a semi-implicit forward step, first order but taken once, so the run
// stays second order).
//
// Filter: d = (nu/2)(X- - 2 X + X+); X += alpha d; X+ -= (1 - alpha) d.
// alpha = 1 is the classical Robert-Asselin filter (first order in dt);
// alpha = 0.53 Williams' choice, which keeps the three-level mean and the
// scheme's second order. nu = 0 switches filtering off.
#pragma once

#include "reference/spectral/dissipation.hpp"
#include "reference/spectral/shallow_water_dynamics.hpp"
#include "reference/spectral/time_stepper.hpp"

namespace sphsw::spectral {

struct TimeFilter {
  double nu = 0.0;    // filter strength
  double alpha = 1.0; // 1: Robert-Asselin; 0.53: Williams (RAW)
};

class SemiImplicitLeapfrog final : public TimeStepper {
public:
  SemiImplicitLeapfrog(ShallowWaterDynamics& dynamics, double dt, Dissipation dissipation, TimeFilter filter,
                       double mean_geopotential);

  // Sets the level n = 'initial' (time 0).
  void start(const ModelState& initial) override;
  // Advances by dt. After it, current() is the state at the new time.
  void step() override;

  const ModelState& current() const override { return current_; }
  long steps_taken() const override { return steps_; }
  double dt() const { return dt_; }

private:
  // next_ <- level n+1 from previous_ (n-1) and current_ (n) over Delta.
  void leapfrog(double Delta);
  // Robert-Asselin-Williams filter of current_ and next_.
  void filter();

  ShallowWaterDynamics& dynamics_;
  double dt_;
  Dissipation dissipation_;
  TimeFilter filter_;
  double mean_geopotential_;
  ModelState previous_, current_, next_, rate_;
  long steps_ = 0;
};

} // namespace sphsw::spectral
