// The spectral model's check that its run is still a solution, as sphsw
// run's (solver/simulation/stability_check.hpp): after every step every
// spectral coefficient of the vorticity, divergence and geopotential must
// be finite; every grid_check_every steps the depth on the model's
// Gaussian grid must be positive; and at every output time every
// synthesised value must be finite and the depth positive. A run that
// fails it has blown up (e.g. W5 at T42 with --dt 21600, 30 times its
// default step): the program stops with exit status 3 and the last state
// that passed the whole check (a grid-checked step or an output) in
// OUT.last-good.nc (docs/design/spectral_model.md).
//
// The per-step check reads the coefficients alone (O(T^2), against the
// step's O(T^3) transforms). Finite is not enough for a last good state
// (W5's above has h = -5.6e24 m one step before its NaN), hence the depth
// on the grid, one scalar synthesis: every step that would cost some 10 %
// of a leapfrog step (about seven transforms), every 10 steps 1 %, as
// sphsw run keeps its last good state at diagnostics steps, every 10.
#pragma once

#include "reference/spectral/model_state.hpp"
#include "reference/spectral/shallow_water_dynamics.hpp"
#include "reference/spectral/spectral_model.hpp"
#include "solver/file_contract/lat_lon_grid.hpp"

#include <optional>
#include <string>

namespace sphsw::spectral {

struct ModelInstability {
  long step = 0;        // the step whose state failed
  double day = 0;       // its time [days]
  std::string quantity; // "vorticity coefficient (l 40, m 3)", "depth h at lat 40.5, lon 100.5"
  double value = 0;
  std::string rule;     // what it should have been
  std::string text() const; // "step 96, day 24: vorticity coefficient (l 40, m 3) = nan (must be finite)"
};

// The first coefficient (vorticity, then divergence, then geopotential;
// m-major) that is not finite. step and day are the caller's to fill.
std::optional<ModelInstability> find_instability(const ModelState& state, const Truncation& truncation);

// Steps between the checks of the depth on the model grid.
inline constexpr long grid_check_every = 10;

// The first point of the model's Gaussian grid where the depth
// geopotential Phi = g h is not positive (or not finite).
std::optional<ModelInstability> find_instability_on_grid(const ShallowWaterDynamics& dynamics,
                                                         const ModelState& state);

// The first value of the output fields that is not finite, else the first
// depth <= 0.
std::optional<ModelInstability> find_instability(const SynthesisedFields& fields, const format::LatLonGrid& grid);

} // namespace sphsw::spectral
