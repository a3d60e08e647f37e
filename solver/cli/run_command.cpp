// sphsw run: one case from particles to a run file, in four steps: resolve
// (solver/run/run_request.hpp: the case, and the settings from the option
// table: defaults, the catalog's [solver] table or the restart file, the
// command line; a --resume's checkpoint), check
// (run length, output days, output path), run (the simulation and its
// driver) and record (the run file's attributes and the file).
#include "solver/cli/commands.hpp"

#include "cases/registry.hpp"
#include "solver/file_contract/field_file.hpp"
#include "solver/file_contract/number_text.hpp"
#include "solver/file_contract/output_days.hpp"
#include "solver/file_contract/provenance.hpp"
#include "solver/file_contract/run_digest_option.hpp"
#include "solver/file_contract/run_attributes.hpp"
#include "solver/base/instruction_set.hpp"
#include "solver/run/memory_estimate.hpp"
#include "solver/output/restart_file.hpp"
#include "solver/run/run_driver.hpp"
#include "solver/simulation/stability_check.hpp"
#include "solver/run/run_request.hpp"
#include "solver/run/run_settings.hpp"
#include "solver/run/scheme_presets.hpp"
#include "solver/output/reconstruction_check.hpp"
#include "solver/output/run_file_size.hpp"

#include <mpi.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

namespace sphsw::cli {

bool& in_collective_phase() {
  static bool flag = false;
  return flag;
}

namespace {

// Where a run that blew up leaves its last good state.
std::string last_good_path(const std::string& out) { return out + ".last-good.nc"; }

// A number in a text (a message, an attribute) that reads back as the same
// double, with %g's six digits at least (100000, not 1e+05).
std::string exact(double x) { return format::round_trip_number(x, 6); }

// The checks before anything is computed: run length, output days, and that
// the output can be written (by the root rank, which writes; every rank
// learns the verdict).
void check(ResolvedRun& run, const RunRequest& r, int rank) {
  const double days = run.days;
  check_number("days", run_ranges::days, days);
  if (run.restart) {
    // A restart never writes over the file it continues (it would replace
    // the outputs so far with the new ones alone).
    std::error_code e1, e2, e3;
    const auto input = std::filesystem::weakly_canonical(r.restart, e1), out = std::filesystem::weakly_canonical(r.out, e2);
    if ((!e1 && !e2 && input == out) || std::filesystem::equivalent(r.restart, r.out, e3))
      throw std::invalid_argument("--out is the --restart file '" + r.restart +
                                  "': a restart never overwrites its input; give another --out");
  }
  if (run.restart && !(days > run.start_day))
    throw std::invalid_argument("--days (the day the run ends, counted from the case's start) must exceed the "
                                "restart file's last day " + std::to_string(run.start_day));
  auto& output_days = run.output_days;
  for (double d : output_days)
    if (!(d > run.start_day && d <= days * (1 + 1e-12)))
      throw std::invalid_argument(run.restart ? "--output-days must lie in (restart day, --days]"
                                              : "--output-days must lie in (0, --days]");
  // The list as given, in order and without repeats, saying so (as sphsw
  // reference and sphsw-spectral do); then the run's end, always an output.
  if (const std::string note = format::make_output_days_increasing(output_days); !note.empty() && rank == 0)
    std::fprintf(stderr, "sphsw: note: %s\n", note.c_str());
  if (std::find(output_days.begin(), output_days.end(), days) == output_days.end()) output_days.push_back(days);
  std::sort(output_days.begin(), output_days.end());
  // Ranks on this machine share its memory.
  MPI_Comm here;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &here);
  int ranks_here = 1;
  MPI_Comm_size(here, &ranks_here);
  MPI_Comm_free(&here);
  check_memory(run.settings.simulation.particles, output_days.size(), ranks_here);
  load_checkpoint(run, r);
  std::string problem;
  if (rank == 0) {
    try {
      format::check_writable(r.out);
      // Of runs of this output killed before they could (SIGKILL): the run
      // file's, the checkpoint's and the last good state's partials whose
      // process no longer runs (a live run's are kept).
      for (const std::string& mine : {r.out, run.checkpoint, last_good_path(r.out)})
        format::remove_stale_partials(mine);
      // The space the run's files will take, before the run rather than
      // after it: the run file, and as much again for its checkpoints (the
      // last one is on disk while the run file is written, and a new one
      // is written beside the old). The estimate is the file's, not its
      // uncompressed size (run_file_size.hpp).
      RunFileShape shape;
      shape.particles = run.settings.simulation.particles;
      shape.outputs = output_days.size();
      shape.vorticity = run.test_case->terms().momentum;
      shape.topography = run.test_case->terms().topography;
      const double need = estimated_run_file_bytes(shape) * (run.checkpoint_every > 0 ? 2 : 1);
      try {
        format::check_free_space(r.out, static_cast<std::size_t>(need));
      } catch (const std::exception& e) {
        throw std::runtime_error(std::string("cannot run: ") + e.what() +
                                 (run.checkpoint_every > 0 ? " (the run file and its checkpoints)" : ""));
      }
    } catch (const std::exception& e) {
      problem = e.what();
    }
  }
  int length = static_cast<int>(problem.size());
  MPI_Bcast(&length, 1, MPI_INT, 0, MPI_COMM_WORLD);
  problem.resize(static_cast<std::size_t>(length));
  MPI_Bcast(problem.data(), length, MPI_CHAR, 0, MPI_COMM_WORLD);
  if (!problem.empty()) throw std::runtime_error(problem);
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  char buf[32];
  const long s = std::lround(seconds);
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%lds", s);
  return buf;
}

// Per-rank figures of the decomposition, as provenance attributes (they
// depend on the rank count; the values of the file do not): owned and ghost
// particles, neighbour ranks, and bytes and messages sent per step.
void add_parallel_figures(const Simulation& sim, const RunSummary& summary, format::Attributes& a, bool talk) {
  const ExchangeStatistics x = sim.exchange_statistics();
  const double steps = std::max<double>(1.0, static_cast<double>(summary.steps));
  // The rank's peak resident memory so far (Linux reports ru_maxrss in KiB):
  // the figure the scaling benchmark compares across rank counts.
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  constexpr int K = 10;
  const double mine[K] = {static_cast<double>(sim.particles().owned), static_cast<double>(x.ghosts),
                          static_cast<double>(x.neighbour_ranks),
                          static_cast<double>(x.refresh_bytes) / steps, static_cast<double>(x.refresh_messages) / steps,
                          static_cast<double>(x.rebuild_bytes) / steps, static_cast<double>(x.rebuild_messages) / steps,
                          x.seconds, static_cast<double>(x.migrated), 1024.0 * static_cast<double>(usage.ru_maxrss)};
  const int ranks = sim.ranks();
  std::vector<double> all(K * static_cast<std::size_t>(ranks));
  MPI_Gather(mine, K, MPI_DOUBLE, all.data(), K, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (sim.rank() != 0) return;
  const char* names[K] = {"owned_particles", "ghost_particles", "neighbour_ranks",
                          "ghost_refresh_bytes_per_step", "ghost_refresh_messages_per_step",
                          "rebuild_bytes_per_step", "rebuild_messages_per_step", "exchange_seconds",
                          "particles_migrated", "peak_resident_bytes"};
  for (int k = 0; k < K; ++k) {
    std::vector<double> per_rank(static_cast<std::size_t>(ranks));
    for (int r = 0; r < ranks; ++r) per_rank[r] = all[K * r + k];
    a.number_lists[std::string("rank_") + names[k]] = per_rank; // one value per rank
  }
  a.numbers["neighbour_list_rebuilds"] = static_cast<double>(sim.rebuilds());
  a.numbers["verlet_skin"] = sim.skin();
  a.numbers["remaps"] = static_cast<double>(sim.remaps());
  a.numbers["remap_largest_mass_correction"] = sim.largest_remap_mass_correction();
  a.numbers["gradient_fit_fallbacks_rank0"] = static_cast<double>(sim.gradient_fit_fallbacks());
  if (talk && ranks > 1)
    for (int r = 0; r < ranks; ++r) {
      const double* f = &all[K * r];
      std::fprintf(stderr,
                   "  rank %d: %.0f owned, %.0f ghosts, %.0f neighbour ranks; per step: ghost refresh %.0f bytes in "
                   "%.1f messages, rebuilds %.0f bytes in %.1f messages; %.1f s in exchanges\n",
                   r, f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]);
    }
}

struct RunOutcome {
  RunSummary summary;
  InitialisationReport init;
  double end_day = 0;
  long first_step = 0;    // the simulation's step count where this run began
  double start_time = 0;  // [s], where it began (a resumed run: the original's)
  double setup_seconds = 0; // wall time of the initialisation (0 for a resumed run)
};

// The simulation from its initial state (or the restart's) to the last
// output day, with progress on stderr. 'out' has the initialisation's
// report even when the run throws (RunUnstable: it blew up).
void execute(ResolvedRun& run, Simulation& sim, RunRecorder& recorder, bool talk, const std::string& restart,
             RunOutcome& out, const CheckpointCallback& checkpoint) {
  RunSchedule schedule;
  if (run.resume) {
    // A resumed run: the checkpoint's state, its outputs and diagnostics so
    // far, and the figures of the run's start (its initialisation report).
    const auto& n = run.resume->attributes.numbers;
    out.init = sim.initialise(run.resume->state);
    out.init.mass_fit.max_relative_error = n.count("mass_fit_depth_error") ? n.at("mass_fit_depth_error") : 0;
    if (n.count("mean_neighbours")) out.init.mean_neighbours = n.at("mean_neighbours");
    recorder.restore(run.checkpoint, static_cast<std::size_t>(n.at("checkpoint_outputs")), sim.rank());
    schedule.resumed = true;
    schedule.first_step = static_cast<long>(n.at("checkpoint_first_step"));
    schedule.start_time = n.at("checkpoint_start_time");
    out.first_step = schedule.first_step;
    out.start_time = schedule.start_time;
    if (talk)
      std::fprintf(stderr, "sphsw: resuming %s at day %g (step %ld)\n", run.checkpoint.c_str(),
                   sim.time() / earth::day, sim.steps());
    run.resume->state = ParticleSnapshot{};
    if (run.restart) run.restart->state = ParticleSnapshot{};
  } else {
    const double started = MPI_Wtime();
    out.init = run.restart ? sim.initialise(run.restart->state) : sim.initialise();
    // The slowest rank's: the set-up ends for the run when it ends there.
    out.setup_seconds = MPI_Wtime() - started;
    MPI_Allreduce(MPI_IN_PLACE, &out.setup_seconds, 1, MPI_DOUBLE, MPI_MAX, sim.communicator());
    out.first_step = sim.steps();
    schedule.start_time = out.start_time = sim.time();
    schedule.first_step = sim.steps();
  }
  if (run.restart) run.restart->state = ParticleSnapshot{}; // the particles are the simulation's now
  const SimulationSettings& s = run.settings.simulation;
  if (talk && run.restart && !run.resume)
    std::fprintf(stderr, "sphsw: restart from %s at day %g (step %ld)\n", restart.c_str(), run.start_day, sim.steps());
  if (talk) {
    std::fprintf(stderr,
                 "sphsw: %s, N = %zu (%s), H = %.1f km, %.1f neighbours, spacing min/mean %.3f, "
                 "mass fit: %d iterations, depth error %.2e, %d rank(s)\n",
                 run.test_case->label().c_str(), sim.global_particles(), point_set_kinds.name(s.point_set).c_str(),
                 out.init.smoothing_length / 1e3, out.init.mean_neighbours, out.init.point_quality.ratio(),
                 out.init.mass_fit.iterations, out.init.mass_fit.max_relative_error, sim.ranks());
    const SetupSeconds& t = out.init.seconds;
    if (!run.resume && !run.restart)
      std::fprintf(stderr,
                   "sphsw: set-up %.2f s (points %.2f, fit %.2f, distribution %.2f, first forces %.2f on rank 0)\n",
                   out.setup_seconds, t.points, t.fit, t.distribute, t.forces);
  }
  for (double d : run.output_days) schedule.output_times.push_back(d * earth::day);
  schedule.diagnostics_every = run.settings.diagnostics_every;
  schedule.checkpoint_every = run.checkpoint_every * earth::day;
  const bool terminal = ::isatty(STDERR_FILENO) && talk;
  const double end = schedule.output_times.back();
  const double t_start = sim.time();
  // Outside a terminal (a log file, a campaign): a line at every output day
  // and at least every tenth of the run, so a long run is never silent.
  double next_tenth = 0.1, last_line_t = -1;
  auto progress = [&](double t, long steps, double wall, bool output) {
    if (!talk) return;
    const double rate = wall > 0 ? steps / wall : 0;
    const double eta_s = t > t_start ? wall * (end - t) / (t - t_start) : NAN;
    if (terminal) {
      std::fprintf(stderr, "\r  day %7.3f / %g   %7.1f steps/s   ETA %-8s", t / earth::day, end / earth::day, rate,
                   format_duration(eta_s).c_str());
      if (output && t >= end) std::fprintf(stderr, "\n");
    } else {
      const double fraction = end > t_start ? (t - t_start) / (end - t_start) : 1.0;
      if ((!output && fraction < next_tenth - 1e-12) || t == last_line_t) return;
      while (next_tenth <= fraction + 1e-12) next_tenth += 0.1;
      last_line_t = t;
      std::fprintf(stderr, "  day %g of %g: %ld steps, %.1f steps/s, ETA %s\n", t / earth::day, end / earth::day,
                   steps, rate, format_duration(eta_s).c_str());
    }
  };
  out.end_day = end / earth::day;
  out.summary = drive(sim, recorder, schedule, progress, checkpoint);
}

// The run file's attributes (docs/user/file_contract.md, "Run files").
format::Attributes record(const ResolvedRun& run, const Simulation& sim, const RunOutcome& out,
                          const std::string& restart) {
  format::Attributes a;
  const Case& c = *run.test_case;
  format::add_identity(a, {"sphsw run: " + c.title(), c.source(), c.id(), c.parameters(), "sph",
                           "N" + std::to_string(sim.global_particles())});
  if (c.options().variant) a.text["variant"] = *c.options().variant;
  add_settings_attributes(run.settings, a);
  a.text["scheme"] = run.scheme;
  if (!run.scheme_departures.empty()) a.text["scheme_departures"] = run.scheme_departures;
  a.numbers["particle_spacing_min_over_mean"] = out.init.point_quality.ratio();
  a.numbers["smoothing_length"] = out.init.smoothing_length;
  a.numbers["mean_neighbours"] = out.init.mean_neighbours;
  if (run.restart) {
    a.text["restart_from"] = format::portable_path(restart);
    a.numbers["restart_day"] = run.start_day;
  }
  if (!run.catalog_note.empty()) a.text["catalog_solver_settings"] = run.catalog_note;
  // After a kill: the same run, bitwise. A portable path, as restart_from
  // and command_line (no absolute path of the machine).
  if (run.resume) a.text["resumed_from"] = format::portable_path(run.checkpoint);
  a.numbers["time_step"] = out.summary.mean_time_step;
  a.numbers["mass_fit_depth_error"] = out.init.mass_fit.max_relative_error;
  if (!run.resume) a.numbers["setup_seconds"] = out.setup_seconds;
  // The pair passes' instruction set: the same results on each, not the
  // same speed (solver/base/instruction_set.hpp).
  a.text["instruction_set"] = name(instruction_set_in_use());
  format::add_run_end(a, out.end_day, out.summary.steps);
  a.numbers["days"] = out.end_day; // the same as run_days, for readers of files before run_days
  return a;
}

// Exit status of a run that blew up, and of one whose output fields failed
// their check against the particles (docs/user/command_line.md,
// docs/design/solver.md).
constexpr int exit_unstable = 3;
constexpr int exit_unreconstructable = 4;

// The provenance attributes; command_line and history are quoted for a
// shell by the file contract (solver/file_contract/shell_quote.hpp:
// `--variant 'u0 doubled'` stays one word), so that either can be pasted to
// run the command again.
void add_provenance(const format::Provenance& provenance, format::Attributes& a) { provenance.add_to(a); }

// A run that failed the stability check: nothing at --out (it is written
// only at the end), the last state that passed the check in
// OUT.last-good.nc (a run file with completed = 0), one line naming the
// step, day, particle and quantity, exit 3. The line says how the last good
// state can be continued: --restart with the same options blows up again
// at the same step (bitwise), and a restart keeps every option of the
// file but one: a last good state may be continued with a smaller --cfl
// (run_request.cpp).
int report_blow_up(const RunUnstable& e, const ResolvedRun& run, const Simulation& sim, const RunRecorder& recorder,
                   RunOutcome& out, const RunRequest& r, format::Provenance& provenance, bool talk) {
  const std::string last_good = last_good_path(r.out);
  std::string where = "; no state passed the check, nothing written";
  if (e.has_last_good) {
    const RunRecorder kept = recorder.up_to(e.last_good, e.last_good_diagnostics, sim);
    // The root holds the state; every rank agrees on its step and time.
    double figures[2] = {static_cast<double>(e.last_good.steps), e.last_good.time};
    MPI_Bcast(figures, 2, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    out.summary.steps = static_cast<long>(figures[0]) - out.first_step;
    out.end_day = figures[1] / earth::day;
    format::Attributes a = record(run, sim, out, r.restart);
    a.numbers["completed"] = 0;
    a.text["incomplete"] = "the run blew up at " + e.instability.text() +
                           "; this is the last state that passed the stability check";
    in_collective_phase() = false;
    add_provenance(provenance, a);
    kept.write(last_good, a, out.summary.steps);
    const std::string cfl = exact(run.settings.simulation.cfl);
    where = "; the last good state (step " + std::to_string(static_cast<long>(figures[0])) + ", day " +
            exact(figures[1] / earth::day) + ") is in " + last_good + " (--restart " + last_good +
            " --cfl C with C below " + cfl + " continues it; the same options blow up again at the same step); "
            "nothing written to " + r.out;
  }
  if (talk && ::isatty(STDERR_FILENO)) std::fprintf(stderr, "\n"); // ends the progress line
  if (sim.rank() == 0) std::fprintf(stderr, "sphsw: unstable: %s%s\n", e.instability.text().c_str(), where.c_str());
  return exit_unstable;
}

// The disk of --out has no room for the finished run file (others filled
// it during the run): the file goes to the temporary directory ($TMPDIR, or
// /tmp) if that has room, and the line says where; else what is kept (a
// checkpoint, which --resume continues) or that nothing is. Exit 2 (a
// failed write) either way. On the root rank, which alone writes.
int keep_run_file(const RunRecorder& recorder, const format::Attributes& a, long steps, const RunRequest& r,
                  const ResolvedRun& run, const std::string& why) {
  namespace fs = std::filesystem;
  const char* tmp = std::getenv("TMPDIR");
  const fs::path elsewhere = fs::path(tmp && *tmp ? tmp : "/tmp") / fs::path(r.out).filename();
  std::string kept;
  std::error_code ec;
  if (!fs::equivalent(elsewhere.parent_path(), fs::path(r.out).has_parent_path() ? fs::path(r.out).parent_path()
                                                                                  : fs::path("."), ec)) {
    try {
      recorder.write(elsewhere.string(), a, steps);
      kept = "; the run file is at " + elsewhere.string() + " instead (move it to " + r.out + ")";
    } catch (const std::exception&) {
    }
  }
  if (kept.empty())
    kept = run.checkpoint_every > 0 && fs::exists(run.checkpoint)
               ? "; the checkpoint " + run.checkpoint + " is kept: free space and run the same command with --resume"
               : "; the computed run is lost (no file system had room for it)";
  std::fprintf(stderr, "sphsw: error: cannot write '%s': %s%s\n", r.out.c_str(), why.c_str(), kept.c_str());
  return 2;
}

int run(const RunRequest& r, int argc, const char* const* argv) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  format::Provenance provenance(argc, argv, ranks);
  ResolvedRun run = resolve(r);
  check(run, r, rank);
  instruction_set_in_use(); // a bad SPHSW_INSTRUCTION_SET fails here, before any work

  SimulationSettings s = run.settings.simulation;
  s.communicator = MPI_COMM_WORLD;
  in_collective_phase() = ranks > 1;
  check_settings(s); // the option table's ranges, before any work
  Simulation sim(*run.test_case, s);
  RunRecorder recorder(sim);
  const bool talk = !r.quiet && rank == 0;
  RunOutcome out;
  // A checkpoint is a run file (restart format) of the outputs so far and
  // the current state as its last time, written atomically; --resume of the
  // same command continues it.
  const std::string identity = run_identity(run, r);
  CheckpointCallback checkpoint;
  if (run.checkpoint_every > 0)
    checkpoint = [&](const ParticleSnapshot& state) {
      const std::size_t outputs = recorder.outputs();
      const RunRecorder kept = recorder.up_to(state, recorder.diagnostics().size(), sim);
      RunOutcome now = out;
      now.summary.steps = state.steps - out.first_step;
      now.end_day = state.time / earth::day;
      format::Attributes a = record(run, sim, now, r.restart);
      a.numbers["completed"] = 0;
      a.text["incomplete"] = "checkpoint at step " + std::to_string(state.steps) + ", day " +
                             exact(state.time / earth::day) + " (sphsw run ... --resume continues it)";
      a.text["checkpoint_of"] = identity;
      a.numbers["checkpoint_outputs"] = static_cast<double>(outputs);
      a.numbers["checkpoint_first_step"] = static_cast<double>(out.first_step);
      a.numbers["checkpoint_start_time"] = out.start_time;
      kept.write(run.checkpoint, a, now.summary.steps);
    };
  try {
    try {
      execute(run, sim, recorder, talk, r.restart, out, checkpoint);
    } catch (const RunUnstable& e) {
      return report_blow_up(e, run, sim, recorder, out, r, provenance, talk);
    }
  } catch (const TooManySteps&) {
    in_collective_phase() = false; // every rank refuses alike: no rank waits in a collective
    throw;                         // bad input: exit 2 (main)
  } catch (const RunUnreconstructable& e) {
    // At an output, a checkpoint or the last good state: the grid fields
    // would be nonsense, so nothing is written (every rank is here).
    in_collective_phase() = false;
    if (talk && ::isatty(STDERR_FILENO)) std::fprintf(stderr, "\n"); // ends the progress line
    if (rank == 0)
      std::fprintf(stderr,
                   "sphsw: output reconstruction failed: %s; the kernel's support is too small for the %s "
                   "reconstruction (--eta %g; give a larger --eta, or --output-reconstruction shepard); nothing "
                   "written to %s\n",
                   e.what(), output_reconstructions.name(s.scheme.output).c_str(), s.scheme.eta,
                   r.out.c_str());
    return exit_unreconstructable;
  }

  format::Attributes a = record(run, sim, out, r.restart);
  add_parallel_figures(sim, out.summary, a, talk);
  in_collective_phase() = false; // the root writes alone from here
  add_provenance(provenance, a);
  if (rank == 0) {
    // The space was there when the run started; if others took it since,
    // the computed run is not thrown away (keep_run_file).
    try {
      format::check_free_space(r.out, recorder.expected_bytes());
    } catch (const std::exception& e) {
      return keep_run_file(recorder, a, out.summary.steps, r, run, e.what());
    }
  }
  recorder.write(r.out, a, out.summary.steps);
  if (rank == 0 && run.checkpoint_every > 0) std::remove(run.checkpoint.c_str()); // the run is whole now
  if (talk)
    std::fprintf(stderr, "sphsw: wrote %s (%ld steps, %.1f s, %.3g us per particle-step per rank, %s)\n",
                 r.out.c_str(), out.summary.steps, out.summary.wall_seconds,
                 1e6 * out.summary.wall_seconds * ranks /
                     (static_cast<double>(out.summary.steps) * static_cast<double>(sim.global_particles())),
                 name(instruction_set_in_use()));
  return 0;
}

} // namespace

Command add_run_command(CLI::App& app, int argc, const char* const* argv) {
  auto r = std::make_shared<RunRequest>();
  auto* sub = app.add_subcommand("run", "Run a test case and write a run file (netCDF-4, CF-1.8).");
  sub->add_option("--case", r->case_id, "Case id: W1..W7, GAL, LSB (case-insensitive); required unless --restart");
  sub->add_option("--restart", r->restart,
                  "Continue from this run file's last particle state (bitwise the same as an unsplit run; case "
                  "and scheme are the file's; --days is the day the run ends)");
  sub->add_option("--alpha", r->alpha, "Rotation angle alpha [rad] (W1, W2, W3, LSB), in [0, pi]")->type_name("FLOAT");
  sub->add_flag("--perturbed", r->perturbed, "Perturbed variant (GAL)");
  sub->add_option("--variant", r->variant,
                  "Catalog variant by name (sphsw cases), e.g. 'u0 doubled' of W2: needed for a variant of other "
                  "case parameters; its alpha and perturbed apply");
  sub->add_option("--days", r->days, "Simulated days, in (0, 1e4] (default: the case's run length)")->type_name("FLOAT");
  sub->add_option("--out,-o", r->out, "Output run file (written atomically)")->required();
  sub->add_option("--output-days", r->output_days, "Comma-separated output days (default: the case's)");
  {
    std::string help = "Scheme preset, a named set of the options below (docs/design/method.md, \"Schemes\"); the "
                       "catalog's [solver] settings and the options given override its values:";
    for (const auto& p : scheme_presets()) {
      help += "\n  " + p.name + ": " + p.summary;
      if (!p.settings.empty()) {
        help += " (";
        for (std::size_t i = 0; i < p.settings.size(); ++i)
          help += (i ? " --" : "--") + p.settings[i].first + " " + p.settings[i].second;
        help += ")";
      }
    }
    sub->add_option("--scheme", r->scheme, help)->default_str(default_scheme_preset())->type_name("NAME");
  }
  // The option table: every setting's option, its help and its default.
  const RunSettings defaults;
  auto texts = std::make_shared<std::map<std::string, std::string>>();
  std::vector<std::pair<std::string, CLI::Option*>> table;
  for (const auto& o : setting_options()) {
    const std::string flags = "--" + o.name + (o.alias.empty() ? "" : "," + o.alias);
    auto* opt = sub->add_option(flags, (*texts)[o.name], o.help)
                    ->default_str(o.text(defaults))
                    ->type_name(o.is_name ? "NAME" : (o.range.whole ? "INT" : "FLOAT"));
    table.emplace_back(o.name, opt);
  }
  sub->add_option("--checkpoint-every", r->checkpoint_every,
                  "Write the state every DAYS of simulated time to OUT.checkpoint (atomically; removed when the run "
                  "completes), in (0, 1e4]")
      ->type_name("DAYS");
  sub->add_flag("--resume", r->resume,
                "Continue from OUT.checkpoint if there is one (it must be of this same command); the finished file "
                "is bitwise the uninterrupted run's");
  sub->add_flag("--quiet,-q", r->quiet, "No progress output");
  format::add_run_digest_option(sub);
  sub->footer("Exit status: 0 done (the run file is at --out); 2 bad input or a failed write (one line on stderr, "
              "nothing written); 3 unstable: a step failed the stability check (non-finite state, depth <= 0, a "
              "particle off the sphere, or the step's Courant number beyond 2 x --cfl); the last good state is in "
              "OUT.last-good.nc (--restart continues it with a smaller --cfl) and nothing is written to --out; 4 an "
              "output's grid depth is no reconstruction of the particles (too small an --eta), nothing written.");
  return [r, texts, table, argc, argv] {
    for (const auto& [name, opt] : table)
      if (opt->count() > 0) r->given[name] = texts->at(name);
    return run(*r, argc, argv);
  };
}

} // namespace sphsw::cli
