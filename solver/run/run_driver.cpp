#include "solver/run/run_driver.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace sphsw {

RunSummary drive(Simulation& sim, RunRecorder& recorder, const RunSchedule& schedule,
                 const ProgressCallback& progress, const CheckpointCallback& checkpoint) {
  const auto start = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const long first_step = schedule.resumed ? schedule.first_step : sim.steps();
  const double t0 = schedule.resumed ? schedule.start_time : sim.time();
  // The last state that passed the stability check, kept at diagnostics
  // steps (a gather, so not at every step): a blown-up run hands it back.
  ParticleSnapshot last_good;
  std::size_t last_good_rows = 0;
  bool has_last_good = false;
  auto keep_good = [&] {
    last_good = sim.snapshot(0);
    last_good_rows = recorder.diagnostics().size();
    has_last_good = true;
  };
  auto check = [&] {
    if (const auto x = find_instability(sim)) {
      RunUnstable e(*x, has_last_good);
      e.last_good = std::move(last_good);
      e.last_good_diagnostics = last_good_rows;
      throw e;
    }
  };
  check();
  if (!schedule.resumed) {
    DiagnosticRecord d = sim.diagnostics();
    d.wall_seconds = 0;
    recorder.record_diagnostics(d);
  }
  keep_good();
  // Checkpoints at the first diagnostics step at or after each multiple of
  // checkpoint_every from the run's start.
  const double every = schedule.checkpoint_every;
  double next_checkpoint = every > 0 ? t0 + every * (std::floor((sim.time() - t0) / every) + 1) : HUGE_VAL;
  auto maybe_checkpoint = [&] {
    if (!checkpoint || sim.time() < next_checkpoint) return;
    checkpoint(last_good); // the state just kept: this step's, after its checks
    while (next_checkpoint <= sim.time()) next_checkpoint += every;
  };
  long local_steps = 0;
  const double resumed_at = sim.time();
  if (const double dt = sim.stable_time_step(); dt > 0 && !schedule.output_times.empty()) {
    const double span = schedule.output_times.back() - sim.time();
    if (span / dt > max_estimated_steps) {
      char line[320];
      std::snprintf(line, sizeof line,
                    "--cfl %g gives a first time step of %.3g s: about %.3g steps to day %g, more than the limit "
                    "of %.0e steps a run may take (the step is --cfl x H / (sqrt(g h) + |u|), or the diffusive "
                    "limit of --diffusion if smaller)",
                    sim.settings().cfl, dt, span / dt, schedule.output_times.back() / 86400.0, max_estimated_steps);
      throw TooManySteps(line);
    }
  }
  for (const double t_out : schedule.output_times) {
    // A checkpoint at an output time is taken after that output's record.
    if (schedule.resumed && t_out <= resumed_at) continue;
    while (sim.time() < t_out) {
      const double remaining = t_out - sim.time();
      const double dt_cfl = sim.stable_time_step();
      if (!std::isfinite(dt_cfl) || dt_cfl <= 0)
        throw std::runtime_error("no stable time step at day " + std::to_string(sim.time() / 86400.0));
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
      check();
      if (diag) {
        DiagnosticRecord d = sim.diagnostics();
        d.wall_seconds = wall();
        recorder.record_diagnostics(d);
        keep_good();
        if (!last) maybe_checkpoint();
      }
      if (progress) progress(sim.time(), local_steps, wall(), false);
    }
    recorder.record_output(sim);
    maybe_checkpoint();
    if (progress) progress(sim.time(), local_steps, wall(), true);
  }
  RunSummary s;
  s.steps = sim.steps() - first_step;
  s.wall_seconds = wall();
  s.mean_time_step = s.steps ? (sim.time() - t0) / static_cast<double>(s.steps) : 0;
  return s;
}

} // namespace sphsw
