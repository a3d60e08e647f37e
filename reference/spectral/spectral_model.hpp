// The spectral transform shallow water model as one object: a case's
// initial state at truncation T, integrated by the semi-implicit leapfrog
// with the chosen dissipation, and its fields synthesised exactly at the
// points of any ring grid (the 1-degree output grid of docs/user/file_contract.md).
#pragma once

#include "cases/case.hpp"
#include "reference/spectral/dissipation.hpp"
#include "reference/spectral/harmonic_transform.hpp"
#include "reference/spectral/initial_state.hpp"
#include "reference/spectral/invariants.hpp"
#include "solver/file_contract/lat_lon_grid.hpp"
#include "reference/spectral/semi_implicit_leapfrog.hpp"
#include "reference/spectral/time_stepper.hpp"

#include <memory>

namespace sphsw::spectral {

enum class TimeScheme {
  semi_implicit_leapfrog, // semi_implicit_leapfrog.hpp, as STSWM
  lawson_rk4,             // lawson_runge_kutta.hpp, fourth order
};

struct ModelConfig {
  int truncation = 42;
  double dt = 0.0; // [s]; 0: default_time_step
  Dissipation dissipation;
  TimeFilter filter; // leapfrog only
  TimeScheme scheme = TimeScheme::semi_implicit_leapfrog;
};

std::string scheme_name(TimeScheme s);

// Dissipation the references use unless told otherwise: the case's catalog
// [spectral] table says which (STSWM's del^4 for W5 and W6, Galewsky's
// nu = 1e5 m^2/s Laplacian for GAL, none for the cases with an exact
// solution, W2 and LSB, where any would be an error).
Dissipation default_dissipation(const Case& c, int truncation);
// The catalog's spectral settings of the case's variant: the variant's own
// (its `spectral = {...}`) where it has them, else the case's [spectral].
const CatalogSpectral& catalog_spectral(const Case& c);

// A time step rounded down to a divisor of one day, so that every
// whole-day output time is a step. Semi-implicit leapfrog: the explicit
// advection limit with margin, dt <= 0.5 a / (T U), U the larger of the
// initial maximum wind and 50 m/s (flows accelerate: W5 reaches ~40 m/s).
// RK4 (explicit gravity waves, imaginary-axis limit 2.83):
// dt <= 1.5 a / ((c + U) (T + 1)), c = sqrt(max Phi) the gravity-wave speed.
double default_time_step(TimeScheme scheme, int truncation, double max_wind_speed, double max_geopotential);

// Fields on an output grid (row-major like the grid), one time.
struct SynthesisedFields {
  std::vector<double> depth, east, north, vorticity; // h, u, v, zeta
};

class SpectralModel {
public:
  SpectralModel(const Case& c, ModelConfig config);

  const ModelConfig& config() const { return config_; }
  double time() const { return static_cast<double>(stepper_->steps_taken()) * config_.dt; }
  long steps_taken() const { return stepper_->steps_taken(); }
  const ModelState& state() const { return stepper_->current(); }
  const RingGrid& grid() const { return transform_->grid(); }
  const ShallowWaterDynamics& dynamics() const { return *dynamics_; }

  // Steps to time t [s]; t must be a whole number of steps from now.
  void advance_to(double t);
  // One step of dt.
  void step() { stepper_->step(); }

  Invariants current_invariants() const { return invariants(*dynamics_, state()); }

  // Exact synthesis of the current state at the cell centres. The depth is
  // the model's free surface minus the case's topography formula at the
  // point, h = (Phi + Phi_s)_T / g - hs(X): the free surface is what the
  // model carries smoothly, and this depth lines up with a model that
  // samples hs exactly (the truncated cone itself rings near its rim).
  SynthesisedFields synthesise(const format::LatLonGrid& grid) const { return synthesise(grid, state()); }
  // The same of another state of this model (the last one that passed the
  // stability check, after a blow-up).
  SynthesisedFields synthesise(const format::LatLonGrid& grid, const ModelState& s) const;

private:
  const Case& case_;
  ModelConfig config_;
  std::unique_ptr<HarmonicTransform> transform_;
  std::unique_ptr<ShallowWaterDynamics> dynamics_;
  std::unique_ptr<TimeStepper> stepper_;
  mutable std::unique_ptr<HarmonicTransform> output_transform_;
  mutable const format::LatLonGrid* output_grid_ = nullptr;
};

} // namespace sphsw::spectral
