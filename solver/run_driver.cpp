#include "solver/run_driver.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace sphsw {

RunSummary drive(Simulation& sim, RunRecorder& recorder, const RunSchedule& schedule,
                 const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const double t0 = sim.time();
  {
    DiagnosticRecord d = sim.diagnostics();
    d.wall_seconds = 0;
    recorder.record_diagnostics(d);
  }
  long local_steps = 0;
  for (const double t_out : schedule.output_times) {
    while (sim.time() < t_out) {
      const double remaining = t_out - sim.time();
      const double dt_cfl = sim.stable_time_step();
      if (!std::isfinite(dt_cfl) || dt_cfl <= 0)
        throw std::runtime_error("the run became unstable at day " + std::to_string(sim.time() / 86400.0) +
                                 " (non-finite state)");
      // Even steps to the output time, so none is a sliver.
      const double steps_left = std::ceil(remaining / dt_cfl * (1 - 1e-12));
      const bool last = steps_left <= 1;
      const double dt = last ? remaining : remaining / steps_left;
      // By the run's global step count, so a restarted run records the same
      // diagnostic steps as the unsplit one.
      const bool diag = (sim.steps() + 1) % schedule.diagnostics_every == 0 || last;
      sim.step(dt, diag);
      if (last) sim.set_time(t_out); // land exactly on the output time
      ++local_steps;
      if (diag) {
        DiagnosticRecord d = sim.diagnostics();
        d.wall_seconds = wall();
        if (!std::isfinite(d.energy) || !std::isfinite(d.h_min))
          throw std::runtime_error("the run became unstable at day " + std::to_string(sim.time() / 86400.0) +
                                   " (non-finite energy or depth)");
        recorder.record_diagnostics(d);
      }
      if (progress) progress(sim.time(), local_steps, wall(), false);
    }
    recorder.record_output(sim);
    if (progress) progress(sim.time(), local_steps, wall(), true);
  }
  RunSummary s;
  s.steps = local_steps;
  s.wall_seconds = wall();
  s.mean_time_step = local_steps ? (sim.time() - t0) / local_steps : 0;
  return s;
}

} // namespace sphsw
