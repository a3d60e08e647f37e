// Drives a Simulation to its output times: the step is the CFL step,
// shortened evenly so that the run lands exactly on each output time;
// diagnostics every few steps; progress on the terminal.
#pragma once

#include "solver/run_recorder.hpp"
#include "solver/simulation.hpp"

#include <functional>
#include <vector>

namespace sphsw {

struct RunSchedule {
  std::vector<double> output_times; // [s], increasing, the last is the end
  int diagnostics_every = 10;       // steps
};

struct RunSummary {
  long steps = 0;
  double wall_seconds = 0;
  double mean_time_step = 0;
};

// progress(simulated seconds, steps so far, wall seconds, output reached?)
using ProgressCallback = std::function<void(double, long, double, bool)>;

RunSummary drive(Simulation& sim, RunRecorder& recorder, const RunSchedule& schedule,
                 const ProgressCallback& progress);

} // namespace sphsw
