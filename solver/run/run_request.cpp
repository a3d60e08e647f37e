#include "solver/run/run_request.hpp"

#include "cases/registry.hpp"
#include "solver/output/isolated_read.hpp"
#include "solver/run/scheme_presets.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>

namespace sphsw {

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

namespace {

// A restarted run continues the same run: its case and variant come from the
// restart file's attributes, and --case, --alpha or --perturbed given on the
// command line must agree with them (otherwise it would not be the run it
// continues). Its settings come from the file likewise (restore_settings).
CaseOptions case_from_restart(const RunRequest& r, const format::Attributes& a, std::string& case_id) {
  const auto c = a.text.find("case");
  const auto m = a.text.find("method");
  if (c == a.text.end() || m == a.text.end())
    throw std::runtime_error("cannot restart from '" + r.restart + "': no attribute '" +
                             (c == a.text.end() ? "case" : "method") + "'");
  if (m->second != "sph") throw std::runtime_error("cannot restart from '" + r.restart + "': not an SPH run file");
  case_id = c->second;
  if (!r.case_id.empty()) {
    std::string given = r.case_id;
    for (auto& ch : given) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    if (given != case_id) throw std::invalid_argument("--case differs from the restart file's case " + case_id);
  }
  CaseOptions o;
  if (const auto it = a.numbers.find("alpha"); it != a.numbers.end()) o.alpha = it->second;
  if (const auto it = a.numbers.find("perturbed"); it != a.numbers.end()) o.perturbed = it->second != 0;
  auto differs = [](const char* option) {
    return std::invalid_argument(std::string("--") + option + " differs from the restart file's value; a restarted "
                                 "run keeps the case and scheme of the run it continues");
  };
  if (!r.alpha.empty() && parse_number("alpha", r.alpha, NumberRange{}) != o.alpha) throw differs("alpha");
  if (r.perturbed && o.perturbed != true) throw differs("perturbed");
  if (const auto it = a.text.find("variant"); it != a.text.end()) o.variant = it->second;
  if (!r.variant.empty() && o.variant != r.variant) throw differs("variant");
  return o;
}

// --scheme's preset; std::invalid_argument naming the presets if unknown.
const SchemePreset& requested_preset(const std::string& name) {
  const SchemePreset* p = find_scheme_preset(name.empty() ? default_scheme_preset() : name);
  if (!p) throw std::invalid_argument("--scheme: no scheme '" + name + "' (" + scheme_preset_names() + ")");
  return *p;
}

// A restart's scheme: its file's attribute `scheme`; a file made before the
// attribute existed has the preset its settings match exactly, if any.
std::string restart_scheme(const format::Attributes& a, const RunSettings& restored) {
  if (const auto it = a.text.find("scheme"); it != a.text.end()) return it->second;
  for (const auto& p : scheme_presets())
    if (scheme_departures(restored, p) == "none") return p.name;
  return "unrecorded";
}

} // namespace

ResolvedRun resolve(const RunRequest& r) {
  ResolvedRun run;
  std::map<std::string, SettingValue> given;
  std::set<std::string> given_names;
  for (const auto& [name, text] : r.given) {
    given[name] = find_setting_option(name)->parse(text);
    given_names.insert(name);
  }
  CaseOptions options;
  std::string case_id = r.case_id;
  if (!r.restart.empty()) {
    // A corrupt file must fail with one line, not abort inside libhdf5.
    probe_read_on_root(r.restart, [&] { read_restart(r.restart); }, MPI_COMM_WORLD);
    run.restart = read_restart(r.restart);
    options = case_from_restart(r, run.restart->attributes, case_id);
    // The last good state of a run that blew up continues, with the same
    // options, to the same blow-up (bitwise); it may be continued with a
    // smaller --cfl instead, which no longer is the unsplit run.
    const auto& a = run.restart->attributes;
    const auto completed = a.numbers.find("completed");
    const auto incomplete = a.text.find("incomplete");
    const bool last_good = completed != a.numbers.end() && completed->second == 0 && incomplete != a.text.end() &&
                           incomplete->second.rfind("the run blew up", 0) == 0;
    restore_settings(run.settings, a, r.restart, given,
                     last_good ? std::set<std::string>{"cfl"} : std::set<std::string>{});
    run.scheme = restart_scheme(a, run.settings);
    if (!r.scheme.empty() && r.scheme != run.scheme)
      throw std::invalid_argument("--scheme " + r.scheme + " differs from the restart file's scheme " + run.scheme +
                                  "; a restarted run keeps the case and scheme of the run it continues");
    run.start_day = run.restart->state.time / earth::day;
  } else if (case_id.empty()) {
    throw std::invalid_argument("--case is required (or --restart RUN.nc)");
  } else {
    if (!r.alpha.empty()) options.alpha = parse_number("alpha", r.alpha, NumberRange{}); // finite; the case checks its range
    if (r.perturbed) options.perturbed = true;
    if (!r.variant.empty()) options.variant = r.variant;
  }
  if (!run.restart) {
    const SchemePreset& preset = requested_preset(r.scheme);
    run.scheme = preset.name;
    apply_scheme_preset(run.settings, preset);
  }
  run.test_case = make_case(case_id, options);
  if (run.restart) check_restart_state(run.restart->state, earth::radius, run.test_case->terms().momentum, r.restart);
  // The catalog's per-case solver settings (the [solver] table of its TOML
  // file) and then its variant's (`solver = {...}` in the variant's entry)
  // replace the solver's defaults, the command line overrides both; a
  // restart has them from its file already.
  if (!run.restart) {
    const CatalogEntry& entry = run.test_case->catalog();
    run.catalog_note = apply_catalog_settings(run.settings, entry, given_names,
                                              entry.variant_of(run.test_case->options()));
  }
  for (const auto& [name, value] : given) find_setting_option(name)->set(run.settings, value);
  // A catalog diffusion (GAL perturbed's) with a scheme the command line
  // chose that cannot diffuse: said here, naming where the diffusion came
  // from and how to run that scheme inviscid, before the Simulation's own
  // refusal (which cannot tell the catalog from the command line).
  const SchemeOptions& scheme = run.settings.simulation.scheme;
  if (!run.restart && scheme.diffusion > 0 && !given_names.count("diffusion") &&
      (scheme.depth != DepthEquation::continuity || scheme.gradient != PressureGradient::least_squares))
    throw std::invalid_argument("the catalog (" + run.test_case->catalog().file + ") sets diffusion = " +
                                find_setting_option("diffusion")->text(run.settings) + " for " +
                                run.test_case->label() +
                                ", which needs --depth continuity and --gradient least-squares; give --diffusion 0 "
                                "to run this scheme without it");
  // A last good state continued with a smaller --cfl: its last step's
  // Courant number was the old --cfl's and passed that check; judged
  // against the new one it would refuse the state before any step of its
  // own. The first step measures it anew.
  if (run.restart && run.restart->attributes.numbers.count("cfl") &&
      run.settings.simulation.cfl != run.restart->attributes.numbers.at("cfl"))
    run.restart->state.last_cfl = 0;
  if (const SchemePreset* preset = find_scheme_preset(run.scheme))
    run.scheme_departures = scheme_departures(run.settings, *preset);

  run.days = !r.days.empty() ? parse_number("days", r.days, run_ranges::days) : run.test_case->default_days();
  if (!r.checkpoint_every.empty())
    run.checkpoint_every = parse_number("checkpoint-every", r.checkpoint_every, run_ranges::checkpoint_every);
  run.checkpoint = r.out + ".checkpoint";
  if (!r.output_days.empty()) {
    run.output_days = parse_number_list(r.output_days, "--output-days");
  } else {
    for (double d : run.test_case->default_output_days())
      if (d < run.days && d > run.start_day) run.output_days.push_back(d);
  }
  return run;
}

// What a checkpoint must have been made by for --resume to continue it:
// the case and its parameters, every option of the table, the run length,
// the output days, the restart it began from and the checkpoint interval,
// as "key=value" lines (not the rank count: runs are bitwise the same at
// any).
std::string run_identity(const ResolvedRun& run, const RunRequest& r) {
  auto number = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    return std::string(buf);
  };
  std::string id = "case=" + run.test_case->id() + "\n";
  // The preset names the method; its options are among the table's below.
  id += "scheme=" + run.scheme + "\n";
  for (const auto& [k, v] : run.test_case->parameters()) id += k + "=" + number(v) + "\n";
  // Every option exactly (17 significant digits, not --help's %g): a
  // checkpoint of --cfl 0.4 is no checkpoint of --cfl 0.4000001.
  for (const auto& o : setting_options()) {
    const SettingValue v = o.get(run.settings);
    id += o.name + "=" + (o.is_name ? std::get<std::string>(v) : number(std::get<double>(v))) + "\n";
  }
  id += "days=" + number(run.days) + "\noutput-days=";
  for (double d : run.output_days) id += number(d) + ",";
  id += "\nrestart=" + r.restart + "\ncheckpoint-every=" + number(run.checkpoint_every) + "\n";
  return id;
}

// --resume: the checkpoint, if there is one, checked against this command.
void load_checkpoint(ResolvedRun& run, const RunRequest& r) {
  if (!r.resume || !std::filesystem::exists(run.checkpoint)) return;
  // The checkpoint is read twice, by read_restart and by the recorder's
  // restore: the probe runs the first and reads all the rest.
  probe_read_on_root(run.checkpoint, [&] {
    read_restart(run.checkpoint);
    read_every_value(run.checkpoint);
  }, MPI_COMM_WORLD);
  RestartFile cp = read_restart(run.checkpoint);
  const auto made_by = cp.attributes.text.find("checkpoint_of");
  if (made_by == cp.attributes.text.end())
    throw std::invalid_argument("--resume: '" + run.checkpoint + "' is not a checkpoint of sphsw run");
  const std::string mine = run_identity(run, r);
  if (made_by->second != mine) {
    // Name the first option that differs.
    std::istringstream a(made_by->second), b(mine);
    std::string la, lb;
    while (std::getline(a, la) && std::getline(b, lb) && la == lb) {}
    throw std::invalid_argument("--resume: '" + run.checkpoint + "' was made with other options (" + la +
                                " there, " + lb + " here); run without --resume to start again");
  }
  check_restart_state(cp.state, earth::radius, run.test_case->terms().momentum, run.checkpoint);
  for (const char* key : {"checkpoint_outputs", "checkpoint_first_step", "checkpoint_start_time"})
    if (!cp.attributes.numbers.count(key))
      throw std::invalid_argument("--resume: '" + run.checkpoint + "' has no attribute " + key);
  run.resume = std::move(cp);
}

} // namespace sphsw
