// sphsw run: one case from particles to a run file.
#include "solver/cli/commands.hpp"

#include "cases/catalog.hpp"
#include "reference/format/field_file.hpp"
#include "reference/format/provenance.hpp"
#include "cases/registry.hpp"
#include "solver/restart_file.hpp"
#include "solver/run_driver.hpp"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

namespace sphsw::cli {

std::vector<double> parse_number_list(const std::string& text, const std::string& option) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double value = 0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(value))
      throw std::invalid_argument(option + ": '" + item + "' is not a number");
    out.push_back(value);
  }
  if (out.empty()) throw std::invalid_argument(option + " needs at least one value");
  return out;
}

bool& in_collective_phase() {
  static bool flag = false;
  return flag;
}

namespace {

struct RunOptions {
  std::string case_id, out, output_days, kernel = "wendland-c2", gradient = "corrected", point_set = "auto";
  std::optional<double> alpha;
  bool perturbed = false;
  std::size_t particles = 10242;
  double days = 0;
  bool days_given = false;
  std::set<std::string> given; // options set on the command line (filled before run())
  double cfl = 0.4, eta = 1.5, viscosity = 1.0, viscosity_beta = 0.0, skin = 0.3, contact = 0.0, contact_strength = 1.0;
  int diagnostics_every = 10;
  bool quiet = false;
  std::string viscosity_switch = "reconstruction";
  std::string restart; // run file to continue from
  int rebalance_every = 10;
};

// A restarted run continues the same run: its case and scheme come from the
// restart file's attributes, and an option given on the command line must
// agree with them (otherwise it would not be the run it continues).
void take_from_restart(RunOptions& o, const format::Attributes& a, const std::string& path) {
  auto text = [&](const char* name) -> std::string {
    const auto it = a.text.find(name);
    if (it == a.text.end()) throw std::runtime_error("cannot restart from '" + path + "': no attribute '" + name + "'");
    return it->second;
  };
  auto number = [&](const char* name) -> double {
    const auto it = a.numbers.find(name);
    if (it == a.numbers.end()) throw std::runtime_error("cannot restart from '" + path + "': no attribute '" + name + "'");
    return it->second;
  };
  if (text("method") != "sph") throw std::runtime_error("cannot restart from '" + path + "': not an SPH run file");
  auto agree = [&](const std::string& option, auto& field, const auto& value) {
    if (o.given.count(option) && !(field == value))
      throw std::invalid_argument("--" + option + " differs from the restart file's value; a restarted run keeps "
                                  "the case and scheme of the run it continues");
    field = value;
  };
  std::string case_id = text("case");
  if (o.given.count("case")) {
    std::string given = o.case_id;
    for (auto& ch : given) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    if (given != case_id) throw std::invalid_argument("--case differs from the restart file's case " + case_id);
  }
  o.case_id = case_id;
  if (a.numbers.count("alpha") && case_id != "GAL") {
    std::optional<double> alpha = number("alpha");
    agree("alpha", o.alpha, alpha);
  }
  if (case_id == "GAL") {
    const bool perturbed = number("perturbed") != 0;
    agree("perturbed", o.perturbed, perturbed);
  }
  agree("particles", o.particles, static_cast<std::size_t>(number("particles")));
  agree("particle-set", o.point_set, text("particle_set"));
  agree("kernel", o.kernel, text("kernel"));
  agree("eta", o.eta, number("eta"));
  agree("gradient", o.gradient, text("pressure_gradient"));
  agree("viscosity", o.viscosity, number("viscosity_alpha"));
  agree("viscosity-beta", o.viscosity_beta, number("viscosity_beta"));
  agree("viscosity-switch", o.viscosity_switch, text("viscosity_switch"));
  agree("contact-radius", o.contact, number("contact_radius"));
  agree("contact-strength", o.contact_strength, number("contact_strength"));
  agree("cfl", o.cfl, number("cfl"));
  agree("skin", o.skin, number("skin"));
  agree("diagnostics-every", o.diagnostics_every, static_cast<int>(number("diagnostics_every")));
  // Every option is now fixed by the file: the catalog's [solver] table
  // (already applied when the file was written) must not override it.
  for (const char* k : {"eta", "cfl", "viscosity", "viscosity-beta", "skin"}) o.given.insert(k);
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
  constexpr int K = 9;
  const double mine[K] = {static_cast<double>(sim.particles().owned), static_cast<double>(x.ghosts),
                          static_cast<double>(x.neighbour_ranks),
                          static_cast<double>(x.refresh_bytes) / steps, static_cast<double>(x.refresh_messages) / steps,
                          static_cast<double>(x.rebuild_bytes) / steps, static_cast<double>(x.rebuild_messages) / steps,
                          x.seconds, static_cast<double>(x.migrated)};
  const int ranks = sim.ranks();
  std::vector<double> all(K * static_cast<std::size_t>(ranks));
  MPI_Gather(mine, K, MPI_DOUBLE, all.data(), K, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (sim.rank() != 0) return;
  const char* names[K] = {"owned_particles", "ghost_particles", "neighbour_ranks",
                          "ghost_refresh_bytes_per_step", "ghost_refresh_messages_per_step",
                          "rebuild_bytes_per_step", "rebuild_messages_per_step", "exchange_seconds",
                          "particles_migrated"};
  for (int k = 0; k < K; ++k) {
    std::string list;
    for (int r = 0; r < ranks; ++r) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%s%.6g", r ? " " : "", all[K * r + k]);
      list += buf;
    }
    a.text[std::string("rank_") + names[k]] = list; // one value per rank
  }
  a.numbers["neighbour_list_rebuilds"] = static_cast<double>(sim.rebuilds());
  if (talk && ranks > 1)
    for (int r = 0; r < ranks; ++r) {
      const double* f = &all[K * r];
      std::fprintf(stderr,
                   "  rank %d: %.0f owned, %.0f ghosts, %.0f neighbour ranks; per step: ghost refresh %.0f bytes in "
                   "%.1f messages, rebuilds %.0f bytes in %.1f messages; %.1f s in exchanges\n",
                   r, f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]);
    }
}

int run(RunOptions o, int argc, const char* const* argv) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  format::Provenance provenance(argc, argv, ranks);
  std::optional<RestartFile> restart;
  if (!o.restart.empty()) {
    restart = read_restart(o.restart);
    take_from_restart(o, restart->attributes, o.restart);
  } else if (o.case_id.empty()) {
    throw std::invalid_argument("--case is required (or --restart RUN.nc)");
  }
  const double start_day = restart ? restart->state.time / earth::day : 0.0;
  CaseOptions co;
  co.alpha = o.alpha;
  if (o.perturbed) co.perturbed = true;
  const auto test_case = make_case(o.case_id, co);
  const double days = o.days_given ? o.days : test_case->default_days();
  // The catalog's per-case solver settings (the [solver] table of its TOML
  // file) replace the solver's defaults; the command line overrides both.
  RunOptions settings = o;
  std::string catalog_note;
  for (const auto& entry : load_catalog())
    if (entry.id == test_case->id())
      for (const auto& [key, value] : entry.solver_options) {
        if (o.given.count(key)) continue;
        if (key == "eta") settings.eta = value;
        else if (key == "cfl") settings.cfl = value;
        else if (key == "viscosity") settings.viscosity = value;
        else if (key == "viscosity-beta") settings.viscosity_beta = value;
        else if (key == "skin") settings.skin = value;
        else throw std::runtime_error(entry.file + ": [solver] " + key + " is not a run option");
        catalog_note += (catalog_note.empty() ? "" : ", ") + key + " = " + std::to_string(value);
      }
  if (!(days > 0) || !std::isfinite(days)) throw std::invalid_argument("--days must be positive");
  if (restart && !(days > start_day))
    throw std::invalid_argument("--days (the day the run ends, counted from the case's start) must exceed the "
                                "restart file's last day " + std::to_string(start_day));
  std::vector<double> output_days;
  if (!o.output_days.empty()) {
    output_days = parse_number_list(o.output_days, "--output-days");
  } else {
    for (double d : test_case->default_output_days())
      if (d < days && d > start_day) output_days.push_back(d);
  }
  for (double d : output_days)
    if (!(d > start_day && d <= days * (1 + 1e-12)))
      throw std::invalid_argument(restart ? "--output-days must lie in (restart day, --days]"
                                          : "--output-days must lie in (0, --days]");
  if (std::find(output_days.begin(), output_days.end(), days) == output_days.end()) output_days.push_back(days);
  std::sort(output_days.begin(), output_days.end());
  output_days.erase(std::unique(output_days.begin(), output_days.end()), output_days.end());
  if (o.diagnostics_every < 1) throw std::invalid_argument("--diagnostics-every must be >= 1");
  if (o.rebalance_every < 0) throw std::invalid_argument("--rebalance-every must be >= 0");
  {
    // The root rank writes; it checks, and every rank learns the verdict.
    std::string problem;
    if (rank == 0) {
      try {
        format::check_writable(o.out);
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

  SimulationSettings s;
  s.particles = settings.particles;
  s.point_set = point_set_kind_from_name(settings.point_set);
  s.cfl = settings.cfl;
  s.scheme.kernel = kernel_shape_from_name(settings.kernel);
  s.scheme.eta = settings.eta;
  s.scheme.gradient = pressure_gradient_from_name(settings.gradient);
  s.scheme.viscosity_alpha = settings.viscosity;
  s.scheme.viscosity_beta = settings.viscosity_beta;
  s.scheme.skin = settings.skin;
  s.scheme.viscosity_switch = viscosity_switch_from_name(settings.viscosity_switch);
  s.scheme.contact_radius = settings.contact;
  s.scheme.contact_strength = settings.contact_strength;
  s.communicator = MPI_COMM_WORLD;
  s.rebalance_every = o.rebalance_every;
  in_collective_phase() = ranks > 1;
  Simulation sim(*test_case, s);
  const InitialisationReport init = restart ? sim.initialise(restart->state) : sim.initialise();
  if (restart) restart->state = ParticleSnapshot{}; // the particles are the simulation's now
  const bool talk = !o.quiet && rank == 0;
  if (talk && restart)
    std::fprintf(stderr, "sphsw: restart from %s at day %g (step %ld)\n", o.restart.c_str(), start_day, sim.steps());
  if (talk) {
    std::fprintf(stderr,
                 "sphsw: %s, N = %zu (%s), H = %.1f km, %.1f neighbours, spacing min/mean %.3f, "
                 "mass fit: %d iterations, depth error %.2e, %d rank(s)\n",
                 test_case->label().c_str(), sim.global_particles(), point_set_name(s.point_set).c_str(),
                 init.smoothing_length / 1e3, init.mean_neighbours, init.point_quality.ratio(),
                 init.mass_fit.iterations, init.mass_fit.max_relative_error, ranks);
  }

  RunRecorder recorder(sim);
  RunSchedule schedule;
  for (double d : output_days) schedule.output_times.push_back(d * earth::day);
  schedule.diagnostics_every = o.diagnostics_every;
  const bool terminal = ::isatty(STDERR_FILENO) && talk;
  const double end = schedule.output_times.back();
  const double t_start = sim.time();
  auto progress = [&](double t, long steps, double wall, bool output) {
    if (!talk) return;
    const double rate = wall > 0 ? steps / wall : 0;
    const double eta_s = t > t_start ? wall * (end - t) / (t - t_start) : NAN;
    if (terminal) {
      std::fprintf(stderr, "\r  day %7.3f / %g   %7.1f steps/s   ETA %-8s", t / earth::day, end / earth::day, rate,
                   format_duration(eta_s).c_str());
      if (output && t >= end) std::fprintf(stderr, "\n");
    } else if (output) {
      std::fprintf(stderr, "  day %g of %g: %ld steps, %.1f steps/s, ETA %s\n", t / earth::day, end / earth::day,
                   steps, rate, format_duration(eta_s).c_str());
    }
  };
  const RunSummary summary = drive(sim, recorder, schedule, progress);

  format::Attributes a;
  a.text["title"] = "sphsw run: " + test_case->title();
  a.text["source"] = test_case->source();
  a.text["case"] = test_case->id();
  for (const auto& [k, v] : test_case->parameters()) a.numbers[k] = v;
  if (test_case->id() == "GAL") a.numbers["perturbed"] = o.perturbed ? 1 : 0;
  a.text["method"] = "sph";
  a.text["resolution"] = "N" + std::to_string(sim.global_particles());
  a.numbers["particles"] = static_cast<double>(sim.global_particles());
  a.text["particle_set"] = point_set_name(s.point_set);
  a.numbers["particle_spacing_min_over_mean"] = init.point_quality.ratio();
  a.text["kernel"] = kernel_name(s.scheme.kernel);
  a.numbers["eta"] = s.scheme.eta;
  a.numbers["smoothing_length"] = init.smoothing_length;
  a.numbers["mean_neighbours"] = init.mean_neighbours;
  a.text["pressure_gradient"] = pressure_gradient_name(s.scheme.gradient);
  a.numbers["viscosity_alpha"] = s.scheme.viscosity_alpha;
  a.numbers["viscosity_beta"] = s.scheme.viscosity_beta;
  a.text["viscosity_switch"] = viscosity_switch_name(s.scheme.viscosity_switch);
  a.numbers["contact_radius"] = s.scheme.contact_radius;
  a.numbers["contact_strength"] = s.scheme.contact_strength;
  a.numbers["cfl"] = s.cfl;
  a.numbers["skin"] = s.scheme.skin;
  a.numbers["diagnostics_every"] = o.diagnostics_every;
  if (restart) {
    a.text["restart_from"] = o.restart;
    a.numbers["restart_day"] = start_day;
  }
  if (!catalog_note.empty()) a.text["catalog_solver_settings"] = catalog_note;
  a.numbers["time_step"] = summary.mean_time_step;
  a.numbers["steps"] = static_cast<double>(summary.steps);
  a.numbers["mass_fit_depth_error"] = init.mass_fit.max_relative_error;
  a.numbers["days"] = end / earth::day;
  add_parallel_figures(sim, summary, a, talk);
  in_collective_phase() = false; // the root writes alone from here
  provenance.add_to(a);
  recorder.write(o.out, a, summary.steps);
  if (talk)
    std::fprintf(stderr, "sphsw: wrote %s (%ld steps, %.1f s, %.3g us per particle-step per rank)\n", o.out.c_str(),
                 summary.steps, summary.wall_seconds,
                 1e6 * summary.wall_seconds * ranks /
                     (static_cast<double>(summary.steps) * static_cast<double>(sim.global_particles())));
  return 0;
}

} // namespace

Command add_run_command(CLI::App& app, int argc, const char* const* argv) {
  auto o = std::make_shared<RunOptions>();
  auto* sub = app.add_subcommand("run", "Run a test case and write a run file (netCDF-4, CF-1.8).");
  sub->add_option("--case", o->case_id, "Case id: W1..W7, GAL, LSB (case-insensitive); required unless --restart");
  sub->add_option("--restart", o->restart,
                  "Continue from this run file's last particle state (bitwise the same as an unsplit run; case "
                  "and scheme are the file's; --days is the day the run ends)")
      ->check(CLI::ExistingFile);
  sub->add_option("--alpha", o->alpha, "Rotation angle alpha [rad] (W1, W2, W3), in [0, pi]");
  sub->add_flag("--perturbed", o->perturbed, "Perturbed variant (GAL)");
  sub->add_option("--particles,-N", o->particles, "Number of particles (>= 642; 10*4^k+2 gives icosahedral sets)")
      ->capture_default_str();
  sub->add_option("--days", o->days, "Simulated days (default: the case's run length)")
      ->each([o](const std::string&) { o->days_given = true; });
  sub->add_option("--out,-o", o->out, "Output run file (written atomically)")->required();
  sub->add_option("--output-days", o->output_days, "Comma-separated output days (default: the case's)");
  sub->add_option("--cfl", o->cfl, "Courant number on (sqrt(g h) + |u|) and H")->capture_default_str();
  sub->add_option("--eta", o->eta, "Smoothing length over mean particle spacing")->capture_default_str();
  sub->add_option("--kernel", o->kernel, "wendland-c2 | wendland-c4")->capture_default_str();
  sub->add_option("--gradient", o->gradient, "Pressure gradient: corrected | symmetric")->capture_default_str();
  sub->add_option("--viscosity", o->viscosity, "Artificial viscosity alpha (0 switches it off)")->capture_default_str();
  sub->add_option("--viscosity-beta", o->viscosity_beta, "Artificial viscosity beta")->capture_default_str();
  sub->add_option("--viscosity-switch", o->viscosity_switch, "reconstruction | balsara | none")->capture_default_str();
  sub->add_option("--contact-radius", o->contact, "Contact repulsion radius over spacing (0 switches it off)")
      ->capture_default_str();
  sub->add_option("--contact-strength", o->contact_strength, "Contact repulsion strength C")->capture_default_str();
  sub->add_option("--skin", o->skin, "Verlet skin, fraction of the kernel support")->capture_default_str();
  sub->add_option("--particle-set", o->point_set, "auto | icosahedral | fibonacci")->capture_default_str();
  sub->add_option("--diagnostics-every", o->diagnostics_every, "Steps between diagnostics")->capture_default_str();
  sub->add_option("--rebalance-every", o->rebalance_every,
                  "Neighbour-list rebuilds between load re-balancing of the ranks (0: never)")
      ->capture_default_str();
  sub->add_flag("--quiet,-q", o->quiet, "No progress output");
  return [o, sub, argc, argv] {
    for (const char* name : {"case", "alpha", "perturbed", "particles", "cfl", "eta", "kernel", "gradient",
                             "viscosity", "viscosity-beta", "viscosity-switch", "contact-radius",
                             "contact-strength", "skin", "particle-set", "diagnostics-every"})
      if (sub->count(std::string("--") + name) > 0) o->given.insert(name);
    return run(*o, argc, argv);
  };
}

} // namespace sphsw::cli
