// Drives a Simulation to its output times: the step is the CFL step,
// shortened evenly so that the run lands exactly on each output time;
// diagnostics every few steps; progress on the terminal. After every step
// the stability check (stability_check.hpp); a failure stops the run with
// the last state that passed it (RunUnstable). Checkpoints of the state at
// diagnostics steps, every so many simulated seconds.
#pragma once

#include "solver/particles/particle_snapshot.hpp"
#include "solver/output/run_recorder.hpp"
#include "solver/simulation/simulation.hpp"
#include "solver/simulation/stability_check.hpp"

#include <functional>
#include <stdexcept>
#include <vector>

namespace sphsw {

struct RunSchedule {
  std::vector<double> output_times; // [s], increasing, the last is the end
  int diagnostics_every = 10;       // steps
  double checkpoint_every = 0;      // [s] of simulated time; 0: no checkpoints
  // A run resumed from a checkpoint: the recorder holds the outputs and
  // diagnostics up to the simulation's time already, and the run's figures
  // (steps, mean step) count from its real start.
  bool resumed = false;
  long first_step = 0;      // the run's start (a resumed run: the original's)
  double start_time = 0;    // [s]
};

struct RunSummary {
  long steps = 0;           // since the run's start (first_step)
  double wall_seconds = 0;  // of this process
  double mean_time_step = 0;
};

// Thrown by drive() when a step fails the stability check.
struct RunUnstable : std::runtime_error {
  RunUnstable(Instability what, bool passed_before)
      : std::runtime_error(what.text()), instability(std::move(what)), has_last_good(passed_before) {}
  Instability instability;
  bool has_last_good;             // false: the first state already failed
  ParticleSnapshot last_good;     // the last state that passed (on the root rank; empty elsewhere)
  std::size_t last_good_diagnostics = 0; // diagnostics rows up to it
};

// The most steps a run may be estimated to take (its span over its first
// CFL step). Every run the option table admits at the default --cfl 0.4
// takes fewer: the largest, 1e9 particles at eta 0.8 for 1e4 days of GAL
// (H = 0.8 x 714 m, signal speed about 400 m/s, first step about 0.57 s),
// about 1.5e9. A run
// beyond it is a step too small to finish (--cfl 1e-300 ran for ever
// without output, its step lost below the time's round-off) and is refused
// before the first step; below it each step is at least 1e-10 of the run's
// span, far above the round-off of the time it is added to.
inline constexpr double max_estimated_steps = 1e10;

// Thrown by drive() before the first step when the run would take more
// than max_estimated_steps. Every rank throws it (the step is global).
struct TooManySteps : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// progress(simulated seconds, steps so far, wall seconds, output reached?)
using ProgressCallback = std::function<void(double, long, double, bool)>;
// checkpoint(state): the recorder holds the outputs and diagnostics up to
// the state's time. Collective (the state is on the root rank).
using CheckpointCallback = std::function<void(const ParticleSnapshot&)>;

RunSummary drive(Simulation& sim, RunRecorder& recorder, const RunSchedule& schedule,
                 const ProgressCallback& progress, const CheckpointCallback& checkpoint = {});

} // namespace sphsw
