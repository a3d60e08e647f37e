// sphsw-spectral: the spectral transform reference model's command line.
//
//   sphsw-spectral run --case W5 --truncation 213 --days 15 --out w5.nc
//
// writes a field file of docs/user/file_contract.md (h, u, v, zeta and hs where
// the case has topography) on the 1-degree grid at the output days. It runs
// the cases whose catalog entry has a [spectral] table, with the default
// dissipation that table names.
#include "solver/file_contract/field_file.hpp"
#include "solver/file_contract/output_days.hpp"
#include "solver/file_contract/provenance.hpp"
#include "solver/file_contract/run_digest_option.hpp"
#include "solver/file_contract/run_attributes.hpp"
#include "cases/registry.hpp"
#include "reference/spectral/coefficient_output.hpp"
#include "reference/spectral/memory_estimate.hpp"
#include "reference/spectral/spectral_model.hpp"
#include "reference/spectral/stability_check.hpp"

#include <CLI/CLI.hpp>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <new>
#include <sstream>

namespace {

using namespace sphsw;
using namespace sphsw::spectral;

struct RunOptions {
  std::string case_id, out, variant;
  int truncation = 42;
  std::optional<double> days;
  double dt = 0;
  std::vector<double> output_days;
  std::optional<double> alpha, hyperdiffusion, diffusion;
  bool perturbed = false;
  bool no_dissipation = false;
  double asselin = 0.0, williams_alpha = 1.0;
  std::string scheme; // empty: the catalog's [spectral] scheme (si-leapfrog unless it says rk4)
  int threads = 1;
  bool quiet = false;
  bool coefficients = false; // also store the spectral coefficients (group coefficients)
};

std::string format_number(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

// Exit status of a run that blew up, as sphsw run's (docs/design/solver.md).
constexpr int exit_unstable = 3;

// Thrown out of the time loop when a state fails the stability check.
struct ModelUnstable : std::runtime_error {
  explicit ModelUnstable(ModelInstability x) : std::runtime_error(x.text()), instability(std::move(x)) {}
  ModelInstability instability;
};

void append(std::vector<double>& all, const std::vector<double>& one) { all.insert(all.end(), one.begin(), one.end()); }

// Every number finite and in its range, before anything runs, in one place
// (CLI11's Range and PositiveNumber checks let NaN through: every
// comparison with it is false).
void check_numbers(const RunOptions& o) {
  auto check = [](const char* name, double x, double low, bool low_open, double high) {
    const bool ok = std::isfinite(x) && (low_open ? x > low : x >= low) && x <= high;
    if (!ok)
      throw std::invalid_argument(std::string("--") + name + " must be a finite number " +
                                  (std::isinf(high) ? std::string(low_open ? "> " : ">= ") + format_number(low)
                                                    : std::string("in ") + (low_open ? "(" : "[") + format_number(low) +
                                                          ", " + format_number(high) + "]") +
                                  ", got " + format_number(x));
  };
  // 1e4 days: far beyond any test case's run (the catalog's longest is 40).
  if (o.days) check("days", *o.days, 0, true, 1e4);
  if (o.dt != 0) check("dt", o.dt, 0, true, 86400);
  if (o.hyperdiffusion) check("hyperdiffusion", *o.hyperdiffusion, 0, false, HUGE_VAL);
  if (o.diffusion) check("diffusion", *o.diffusion, 0, false, HUGE_VAL);
  check("asselin", o.asselin, 0, false, 1);
  check("filter-alpha", o.williams_alpha, 0, false, 1);
  for (double d : o.output_days) check("output-days", d, 0, true, 1e4);
}

int run(const RunOptions& o, int argc, char** argv) {
  format::Provenance provenance(argc, argv, 1);
  check_numbers(o);
  omp_set_num_threads(o.threads);
  CaseOptions case_options;
  case_options.alpha = o.alpha;
  if (o.perturbed) case_options.perturbed = true;
  // A variant of other case parameters (W2's "u0 doubled") is named, as for
  // sphsw run: the model starts from the case's fields, so it runs whatever
  // parameters the catalog's variant sets.
  if (!o.variant.empty()) case_options.variant = o.variant;
  const auto c = make_case(o.case_id, case_options);
  if (!c->catalog().spectral.supported)
    throw std::invalid_argument("case " + c->id() + " is not one the spectral model runs (its catalog file " +
                                c->catalog().file + " has no [spectral] table)");

  const double days = o.days ? *o.days : c->default_days();
  std::vector<double> output_days = o.output_days.empty() ? c->default_output_days() : o.output_days;
  if (o.days && o.output_days.empty()) output_days = {days};
  for (double d : output_days)
    if (!(d > 0 && d <= days + 1e-12))
      throw std::invalid_argument("output day " + format_number(d) + " lies outside (0, " + format_number(days) + "]");
  // In order and without repeats (validate score refuses a repeated time),
  // saying so, as sphsw run and sphsw reference do.
  if (const std::string note = format::make_output_days_increasing(output_days); !note.empty())
    std::cerr << "sphsw-spectral: note: " << note << '\n';
  // The run ends at --days, whose state is always an output, as in sphsw
  // run: an --output-days list that ends earlier is where the run writes on
  // its way (before, the model stopped at its last output day and marked
  // the short file completed).
  if (output_days.back() < days) output_days.push_back(days);
  format::check_writable(o.out);

  ModelConfig config;
  config.truncation = o.truncation;
  config.dt = o.dt;
  int dissipation_choices = (o.hyperdiffusion ? 1 : 0) + (o.diffusion ? 1 : 0) + (o.no_dissipation ? 1 : 0);
  if (dissipation_choices > 1)
    throw std::invalid_argument("give at most one of --hyperdiffusion, --diffusion, --no-dissipation");
  if (o.hyperdiffusion) config.dissipation = Dissipation::hyperdiffusion(*o.hyperdiffusion);
  else if (o.diffusion) config.dissipation = Dissipation::laplacian(*o.diffusion);
  else if (o.no_dissipation) config.dissipation = Dissipation::none();
  else config.dissipation = default_dissipation(*c, o.truncation);
  if (config.dissipation.coefficient < 0) throw std::invalid_argument("dissipation coefficient must be >= 0");
  config.filter = {o.asselin, o.williams_alpha};
  const std::string scheme = o.scheme.empty() ? catalog_spectral(*c).scheme : o.scheme;
  config.scheme = scheme == "rk4" ? TimeScheme::lawson_rk4 : TimeScheme::semi_implicit_leapfrog;
  if (config.scheme == TimeScheme::lawson_rk4 && o.asselin > 0)
    throw std::invalid_argument("--asselin applies to the leapfrog scheme only");

  // Up front, before the model allocates: a truncation the machine cannot
  // hold is refused, not a std::bad_alloc (or the OOM killer) later.
  check_model_memory(o.truncation, output_days.size(), o.coefficients);
  SpectralModel model(*c, config);
  const double dt = model.config().dt;
  for (double d : output_days) {
    const double steps = d * earth::day / dt;
    if (std::abs(steps - std::round(steps)) > 1e-9 * steps)
      throw std::invalid_argument("output day " + format_number(d) + " is not a whole number of steps of dt = " +
                                  format_number(dt) + " s");
  }

  const auto grid = format::LatLonGrid::one_degree(earth::radius);
  format::FieldFile file;
  file.grid = grid;
  auto h = format::depth_variable(), u = format::zonal_wind_variable(), v = format::meridional_wind_variable(),
       zeta = format::vorticity_variable();
  h.long_name += ": model free surface (exact spectral synthesis at the cell centre) minus the case's hs there";
  const Invariants start = model.current_invariants();
  Invariants last = start;
  if (!o.quiet)
    std::fprintf(stderr, "%s T%d grid %zux%zu %s dt %g s, %s %g\n", c->label().c_str(), o.truncation,
                 model.grid().nlon, model.grid().nrings(), scheme.c_str(), dt, config.dissipation.operator_name().c_str(),
                 config.dissipation.coefficient);
  // A progress line as each tenth of the run is reached, so that a run
  // outside a terminal is never silent for long. After every step the
  // stability check (stability_check.hpp); the last state that passed all
  // of it (at a grid check or an output) is kept.
  const Truncation truncation(o.truncation);
  const long total_steps = std::lround(output_days.back() * earth::day / dt);
  int next_tenth = 1;
  ModelState last_good = model.state();
  long last_good_step = model.steps_taken();
  auto unstable = [&](ModelInstability x) {
    x.step = model.steps_taken();
    x.day = model.time() / earth::day;
    return ModelUnstable(std::move(x));
  };
  auto advance = [&](double t) {
    const long target = std::lround(t / dt);
    while (model.steps_taken() < target) {
      model.step();
      if (auto x = find_instability(model.state(), truncation)) throw unstable(std::move(*x));
      const long done = model.steps_taken();
      if (done % grid_check_every == 0) {
        if (auto x = find_instability_on_grid(model.dynamics(), model.state())) throw unstable(std::move(*x));
        last_good = model.state();
        last_good_step = done;
      }
      const long tenth = static_cast<long>(std::ceil(next_tenth * static_cast<double>(total_steps) / 10.0));
      if (done >= tenth) {
        while (next_tenth <= 10 && std::ceil(next_tenth * static_cast<double>(total_steps) / 10.0) <= done) ++next_tenth;
        if (!o.quiet) {
          const double wall = provenance.wall_seconds();
          const double eta = done > 0 ? wall * static_cast<double>(total_steps - done) / static_cast<double>(done) : 0;
          std::fprintf(stderr, "  day %g of %g: %ld steps, %.1f steps/s, ETA %.0f s\n", model.time() / earth::day,
                       output_days.back(), done, wall > 0 ? static_cast<double>(done) / wall : 0.0, eta);
        }
      }
    }
  };
  std::unique_ptr<CoefficientRecorder> recorder;
  if (o.coefficients) recorder = std::make_unique<CoefficientRecorder>(o.truncation, earth::radius, earth::gravity);
  auto record = [&](double t, const ModelState& state, const SynthesisedFields& f) {
    if (recorder) recorder->record(t, state, model.dynamics().surface_geopotential());
    file.time_seconds.push_back(t);
    append(h.values, f.depth);
    append(u.values, f.east);
    append(v.values, f.north);
    append(zeta.values, f.vorticity);
  };
  // The file: the outputs recorded so far, and the attributes of a run to
  // 'run_days' after 'steps' steps with the invariants 'end'; completed = 1
  // unless 'incomplete' says why not.
  auto write = [&](const std::string& path, double run_days, long steps, const Invariants& end,
                   const std::string& incomplete) {
    file.variables = {h, u, v, zeta};
    if (c->terms().topography) {
      auto hs = format::topography_variable();
      hs.long_name += " (the case's formula at the cell centre)";
      hs.values.resize(grid.size());
      for (std::size_t j = 0; j < grid.nlat(); ++j)
        for (std::size_t i = 0; i < grid.nlon(); ++i)
          hs.values[grid.index(j, i)] = c->topography(grid.position(j, i, earth::radius));
      file.variables.push_back(hs);
    }
    auto& a = file.attributes;
    format::add_identity(a, {c->title(), c->source(), c->id(), c->parameters(), "spectral", "T" + std::to_string(o.truncation)});
    format::add_run_end(a, run_days, steps);
    if (!incomplete.empty()) {
      a.numbers["completed"] = 0;
      a.text["incomplete"] = incomplete;
    }
    if (c->options().variant) a.text["variant"] = *c->options().variant;
    a.numbers["truncation"] = o.truncation;
    a.text["truncation_type"] = "triangular";
    a.text["transform_grid"] = "Gaussian " + std::to_string(model.grid().nlon) + " x " +
                               std::to_string(model.grid().nrings()) + " (lon x lat)";
    a.numbers["dt"] = dt;
    a.text["time_scheme"] = scheme_name(config.scheme);
    const bool leapfrog = config.scheme == TimeScheme::semi_implicit_leapfrog;
    if (leapfrog) {
      a.numbers["time_filter_nu"] = config.filter.nu;
      a.numbers["time_filter_alpha"] = config.filter.alpha;
    }
    std::string dissipation = config.dissipation.operator_name();
    if (config.dissipation.active())
      dissipation += std::string(" of vorticity, divergence and free-surface geopotential, ") +
                     (leapfrog ? "implicit over each leapfrog step" : "integrated exactly (integrating factor)");
    a.text["dissipation"] = dissipation;
    a.numbers["dissipation_coefficient"] = config.dissipation.coefficient;
    if (config.dissipation.active()) a.text["dissipation_coefficient_units"] = config.dissipation.coefficient_units();
    a.text["spherical_harmonic_library"] = "libsharp 1.0.0";
    a.text["output_synthesis"] = "exact spectral synthesis at the cell centres (no interpolation)";
    a.numbers["mass_drift"] = (end.mass - start.mass) / start.mass;
    a.numbers["energy_drift"] = (end.energy - start.energy) / start.energy;
    a.numbers["potential_enstrophy_drift"] =
        (end.potential_enstrophy - start.potential_enstrophy) / start.potential_enstrophy;
    a.numbers["threads"] = o.threads;
    provenance.add_to(a);
    if (recorder) file.add_groups = [&recorder](int ncid) { recorder->add_group(ncid); };
    format::write_field_file(path, file);
  };
  long last_output_step = -1;
  try {
    for (double d : output_days) {
      advance(d * earth::day);
      const SynthesisedFields f = model.synthesise(grid);
      if (auto x = find_instability(f, grid)) throw unstable(std::move(*x));
      record(d * earth::day, model.state(), f);
      last_output_step = last_good_step = model.steps_taken();
      if (last_good_step % grid_check_every != 0) last_good = model.state(); // else kept already
      last = model.current_invariants();
      if (!o.quiet)
        std::fprintf(stderr, "day %g: mass %.3e energy %.3e enstrophy %.3e (relative drifts), %.1f s\n", d,
                     (last.mass - start.mass) / start.mass, (last.energy - start.energy) / start.energy,
                     (last.potential_enstrophy - start.potential_enstrophy) / start.potential_enstrophy,
                     provenance.wall_seconds());
    }
  } catch (const ModelUnstable& e) {
    // As sphsw run (docs/design/solver.md, "Exit statuses"): nothing at
    // --out; OUT.last-good.nc holds the outputs so far and the last state
    // that passed the check as its last time (completed = 0, the attribute
    // incomplete saying why); one line; exit 3.
    const bool recorded = last_good_step == last_output_step;
    const double good_time = recorded ? file.time_seconds.back() : static_cast<double>(last_good_step) * dt;
    Invariants good = last;
    if (!recorded) {
      record(good_time, last_good, model.synthesise(grid, last_good));
      good = invariants(model.dynamics(), last_good);
    }
    const std::string last_good_path = o.out + ".last-good.nc";
    write(last_good_path, good_time / earth::day, last_good_step, good,
          "the run blew up at " + e.instability.text() + "; this is the last state that passed the stability check");
    std::fprintf(stderr,
                 "sphsw-spectral: unstable: %s; the last good state (step %ld, day %.6g) is in %s; nothing "
                 "written to %s\n",
                 e.instability.text().c_str(), last_good_step, good_time / earth::day, last_good_path.c_str(),
                 o.out.c_str());
    return exit_unstable;
  }
  // The model integrates to --days, its last output day.
  write(o.out, output_days.back(), model.steps_taken(), last, "");
  if (!o.quiet) std::fprintf(stderr, "wrote %s (%.1f s)\n", o.out.c_str(), provenance.wall_seconds());
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"sphsw-spectral: global spectral transform shallow water reference model"};
  app.require_subcommand(1);
  app.set_version_flag("--version", sphsw::format::version_text("sphsw-spectral"), "version, git commit and build type");
  RunOptions o;
  auto* r = app.add_subcommand("run", "integrate a case and write a field file on the 1-degree grid");
  r->add_option("--case", o.case_id, "case id: a catalog case with a [spectral] table (sphsw cases)")->required();
  r->add_option("--truncation,-T", o.truncation, "triangular truncation T")->check(CLI::Range(1, 2000));
  r->add_option("--days", o.days, "days to integrate (default: the case's)");
  r->add_option("--out", o.out, "output field file (netCDF)")->required();
  r->add_option("--output-days", o.output_days, "output days, comma separated (default: the case's, or --days)")
      ->delimiter(',');
  r->add_option("--dt", o.dt, "time step [s], in (0, 86400] (default from T and the initial wind)");
  r->add_option("--alpha", o.alpha, "rotation angle [rad] (W2, LSB)");
  r->add_flag("--perturbed", o.perturbed, "perturbed variant (GAL), as sphsw run --perturbed");
  r->add_option("--variant", o.variant,
                "catalog variant by name (sphsw cases), as sphsw run --variant, e.g. 'u0 doubled' of W2");
  r->add_option("--hyperdiffusion", o.hyperdiffusion, "del^4 coefficient K4 [m^4/s]");
  r->add_option("--diffusion", o.diffusion, "del^2 coefficient nu [m^2/s]");
  r->add_flag("--no-dissipation", o.no_dissipation, "no dissipation at all");
  r->add_option("--scheme", o.scheme, "time scheme: si-leapfrog (as STSWM) or rk4 (Lawson RK4, fourth order); default: the catalog's [spectral] scheme")
      ->check(CLI::IsMember({"si-leapfrog", "rk4"}));
  r->add_option("--asselin", o.asselin, "time filter strength nu, in [0, 1] (0: off)");
  r->add_option("--filter-alpha", o.williams_alpha, "RAW filter alpha, in [0, 1] (1 Robert-Asselin, 0.53 Williams)");
  r->add_option("--threads", o.threads, "OpenMP threads for the transforms")->check(CLI::Range(1, 256));
  r->add_flag("--quiet,-q", o.quiet, "no progress lines");
  format::add_run_digest_option(r);
  r->add_flag("--coefficients", o.coefficients,
              "also store the spectral coefficients of each output state (group coefficients: free surface, "
              "vorticity, Cartesian wind), so that validate synthesises the reference at any model's points");
  r->footer("Exit status: 0 done (the file is at --out); 2 bad input (one line on stderr, nothing written: an "
            "option out of range, an output day off the run, a truncation needing more memory than the machine "
            "has), a failed write or running out of memory; 3 unstable: a step's state failed the stability "
            "check (a non-finite coefficient, or a non-finite value or depth <= 0 at an output); the last good "
            "state is in OUT.last-good.nc and nothing is written to --out.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line and exit 2 for bad usage, as sphsw (not CLI11's own codes).
    std::cerr << "sphsw-spectral: error: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    return run(o, argc, argv);
  } catch (const std::bad_alloc&) {
    // The up-front estimate (memory_estimate.hpp) let the run start, yet an
    // allocation failed (other processes took the memory meanwhile, or the
    // estimate is short): one line that says so, not a bare std::bad_alloc.
    std::cerr << "sphsw-spectral: error: out of memory at truncation T" << o.truncation
              << " (std::bad_alloc); the up-front estimate was "
              << format_number(estimated_model_bytes(o.truncation, o.output_days.size() + 1, o.coefficients) / 1e9)
              << " GB; try a smaller --truncation, or free memory\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sphsw-spectral: error: " << e.what() << '\n';
    return 2;
  }
}
