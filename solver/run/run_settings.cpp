#include "solver/run/run_settings.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <type_traits>

namespace sphsw {

namespace {

std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

// An option whose value is a number held by the member that 'member'
// returns (a generic lambda, so that it serves both const and non-const
// settings).
template <class Member>
SettingOption number_option(std::string name, std::string attribute, std::string help, NumberRange range,
                            Member member) {
  SettingOption o;
  o.name = std::move(name);
  o.attribute = std::move(attribute);
  o.help = std::move(help);
  o.range = range;
  o.get = [member](const RunSettings& s) -> SettingValue { return static_cast<double>(member(s)); };
  o.assign = [member](RunSettings& s, const SettingValue& v) {
    auto& m = member(s);
    m = static_cast<std::remove_reference_t<decltype(m)>>(std::get<double>(v));
  };
  return o;
}

// An option whose value is one of the names of an enumeration.
template <class Enum, class Member>
SettingOption name_option(std::string name, std::string attribute, std::string help, const Names<Enum>& names,
                          Member member) {
  SettingOption o;
  o.name = std::move(name);
  o.attribute = std::move(attribute);
  o.help = std::move(help) + ": " + names.list(" | ");
  o.is_name = true;
  o.get = [&names, member](const RunSettings& s) -> SettingValue { return names.name(member(s)); };
  o.assign = [&names, member](RunSettings& s, const SettingValue& v) {
    member(s) = names.from_name(std::get<std::string>(v));
  };
  return o;
}

std::vector<SettingOption> make_options() {
  std::vector<SettingOption> all;
  // Upper bounds catch typos (an exponent too many) before a run starts;
  // each says why it lies where it does. Counts are bounded so that their
  // conversion to the member's integer type is defined.
  // particles: 642 is the smallest icosahedral set on which every case's
  // kernel support has neighbours; above 1e9 no machine holds the set (about
  // 5 kB per particle, memory_estimate.hpp checks the actual machine).
  auto particles = number_option("particles", "particles",
                                 "Number of particles (642 to 1e9; 10*4^k+2 gives icosahedral sets)",
                                 {642.0, 1e9, false, false, true},
                                 [](auto& s) -> auto& { return s.simulation.particles; });
  particles.alias = "-N";
  particles.from_catalog = false; // a case's resolutions are its ladder
  all.push_back(particles);
  all.push_back(name_option("particle-set", "particle_set", "Particle set", point_set_kinds,
                            [](auto& s) -> auto& { return s.simulation.point_set; }));
  // A jitter of 0.4 spacings moves two neighbours at most 0.8 spacings
  // towards each other, less than the closest pair's distance on either set
  // (about 0.87 of the mean spacing, the diagnostics' spacing_min_over_mean):
  // no two particles can meet.
  all.push_back(number_option("jitter", "jitter",
                              "Move each particle of the initial (and remap) set by this fraction of the mean "
                              "spacing, in a direction seeded by --jitter-seed and the particle id; in [0, 0.4]",
                              {0.0, 0.4}, [](auto& s) -> auto& { return s.simulation.jitter; }));
  // Seeds are whole numbers a double holds exactly.
  all.push_back(number_option("jitter-seed", "jitter_seed", "Seed of the --jitter directions, in [0, 2^53]",
                              {0.0, 9007199254740992.0, false, false, true},
                              [](auto& s) -> auto& { return s.simulation.jitter_seed; }));
  all.push_back(name_option("kernel", "kernel", "Kernel", kernel_shapes,
                            [](auto& s) -> auto& { return s.simulation.scheme.kernel; }));
  all.push_back(number_option("eta", "eta", "Smoothing length over mean particle spacing", {0.8, 6.0},
                              [](auto& s) -> auto& { return s.simulation.scheme.eta; }));
  all.push_back(name_option("gradient", "pressure_gradient", "Pressure gradient", pressure_gradients,
                            [](auto& s) -> auto& { return s.simulation.scheme.gradient; }));
  all.push_back(name_option("depth", "depth_equation", "Depth equation", depth_equations,
                            [](auto& s) -> auto& { return s.simulation.scheme.depth; }));
  all.push_back(number_option("remap-every", "remap_every",
                              "Steps between remappings onto the reference particle set (0: never), in [0, 1e9]",
                              {0.0, 1e9, false, false, true},
                              [](auto& s) -> auto& { return s.simulation.scheme.remap_every; }));
  all.push_back(number_option("remap-degree", "remap_degree",
                              "Degree of the moving least squares that carries the flow onto the reference set at a remap, in [1, 3]",
                              {1.0, 3.0, false, false, true},
                              [](auto& s) -> auto& { return s.simulation.scheme.remap_degree; }));
  all.push_back(name_option("remap-interpolation", "remap_interpolation",
                            "Interpolation onto the reference set at a remap", remap_interpolations,
                            [](auto& s) -> auto& { return s.simulation.scheme.remap_interpolation; }));
  all.push_back(name_option("output-reconstruction", "output_reconstruction",
                            "Reconstruction of the output fields on the grid", output_reconstructions,
                            [](auto& s) -> auto& { return s.simulation.scheme.output; }));
  // Monaghan's alpha and beta are of order 1 (Monaghan 1992: alpha = 1,
  // beta = 2); ten times the largest in use is the bound.
  all.push_back(number_option("viscosity", "viscosity_alpha", "Artificial viscosity alpha, in [0, 20] (0 switches it off)",
                              {0.0, 20.0}, [](auto& s) -> auto& { return s.simulation.scheme.viscosity_alpha; }));
  all.push_back(number_option("viscosity-beta", "viscosity_beta", "Artificial viscosity beta, in [0, 20]", {0.0, 20.0},
                              [](auto& s) -> auto& { return s.simulation.scheme.viscosity_beta; }));
  all.push_back(name_option("viscosity-switch", "viscosity_switch", "Viscosity switch", viscosity_switches,
                            [](auto& s) -> auto& { return s.simulation.scheme.viscosity_switch; }));
  // The repulsion acts on listed pairs only, those within the support
  // 2 eta spacings >= 1.6 spacings (eta >= 0.8): a larger radius would act
  // on some pairs within it and not on others.
  all.push_back(number_option("contact-radius", "contact_radius",
                              "Contact repulsion radius over spacing, in [0, 1.6] (0 switches it off)", {0.0, 1.6},
                              [](auto& s) -> auto& { return s.simulation.scheme.contact_radius; }));
  // C scales a potential against the pressure force of a depth change of h
  // over H: C of order 1 balances it; beyond 100 the repulsion is stiffer
  // than the gravity waves by a factor the CFL step (set by the waves and
  // the flow alone) does not resolve. A negative C attracts: no repulsion.
  all.push_back(number_option("contact-strength", "contact_strength", "Contact repulsion strength C, in [0, 100]",
                              {0.0, 100.0}, [](auto& s) -> auto& { return s.simulation.scheme.contact_strength; }));
  // Galewsky et al.'s 1e5 m^2/s is the one value in use; 1e7, a hundred
  // times it, damps the smallest scale of N = 2562 (H about 670 km) in
  // H^2 / nu, half a day, and the jet itself (1000 km) within days: no test
  // case means more, and the bound catches an exponent too many.
  auto diffusion = number_option("diffusion", "diffusion",
                                 "Explicit del^2 diffusion nu [m^2/s] of the velocity and the free surface h + hs, "
                                 "in [0, 1e7] (0 switches it off; needs --depth continuity)",
                                 {0.0, 1e7}, [](auto& s) -> auto& { return s.simulation.scheme.diffusion; });
  diffusion.default_when_unrecorded = true; // every run before the option was inviscid
  all.push_back(diffusion);
  all.push_back(number_option("cfl", "cfl", "Courant number on (sqrt(g h) + |u|) and H", {0.0, 2.0, true, false},
                              [](auto& s) -> auto& { return s.simulation.cfl; }));
  all.push_back(number_option("skin", "skin",
                              "Verlet skin, fraction of the kernel support, in [0, 1]: the largest a run uses; a "
                              "remapping run takes less if its initial flow needs less for a list to last one remap "
                              "cycle, but at least the smaller of 0.3 and this (the run file's verlet_skin)",
                              {0.0, 1.0},
                              [](auto& s) -> auto& { return s.simulation.scheme.skin; }));
  all.push_back(number_option("diagnostics-every", "diagnostics_every", "Steps between diagnostics (1 to 1e9)",
                              {1.0, 1e9, false, false, true},
                              [](auto& s) -> auto& { return s.diagnostics_every; }));
  all.push_back(number_option("rebalance-every", "",
                              "Neighbour-list rebuilds between load re-balancing of the ranks (0: never; at most 1e9)",
                              {0.0, 1e9, false, false, true},
                              [](auto& s) -> auto& { return s.simulation.rebalance_every; }));
  return all;
}

void validate(const SettingOption& o, const SettingValue& v) {
  if (o.is_name) {
    if (!std::holds_alternative<std::string>(v)) throw std::invalid_argument("--" + o.name + " takes a name");
    RunSettings scratch;
    o.assign(scratch, v); // throws for an unknown name
  } else {
    if (!std::holds_alternative<double>(v)) throw std::invalid_argument("--" + o.name + " takes a number");
    check_number(o.name, o.range, std::get<double>(v));
  }
}

} // namespace

void check_number(const std::string& name, const NumberRange& r, double x) {
  const std::string got = ", got " + number_text(x);
  if (!std::isfinite(x)) throw std::invalid_argument("--" + name + " must be a finite number" + got);
  if (r.whole && x != std::floor(x)) throw std::invalid_argument("--" + name + " must be a whole number" + got);
  const bool low_ok = r.low_open ? x > r.low : x >= r.low;
  const bool high_ok = r.high_open ? x < r.high : x <= r.high;
  if (low_ok && high_ok) return;
  if (std::isinf(r.high))
    throw std::invalid_argument("--" + name + " must be " + (r.low_open ? "> " : ">= ") + number_text(r.low) + got);
  throw std::invalid_argument("--" + name + " must lie in " + (r.low_open ? "(" : "[") + number_text(r.low) + ", " +
                              number_text(r.high) + (r.high_open ? ")" : "]") + got);
}

double parse_number(const std::string& name, const std::string& text) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::out_of_range&) {
    throw std::invalid_argument("--" + name + ": '" + text + "' is out of the range of a double");
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) throw std::invalid_argument("--" + name + ": '" + text + "' is not a number");
  return value;
}

double parse_number(const std::string& name, const std::string& text, const NumberRange& range) {
  const double x = parse_number(name, text);
  check_number(name, range, x);
  return x;
}

void SettingOption::set(RunSettings& s, const SettingValue& value) const {
  validate(*this, value);
  assign(s, value);
}

SettingValue SettingOption::parse(const std::string& text) const {
  if (is_name) return text;
  return parse_number(name, text);
}

std::string SettingOption::text(const RunSettings& s) const {
  const SettingValue v = get(s);
  return is_name ? std::get<std::string>(v) : number_text(std::get<double>(v));
}

const std::vector<SettingOption>& setting_options() {
  static const std::vector<SettingOption> all = make_options();
  return all;
}

const SettingOption* find_setting_option(const std::string& name) {
  for (const auto& o : setting_options())
    if (o.name == name) return &o;
  return nullptr;
}

void check_settings(const SimulationSettings& s) {
  RunSettings r;
  r.simulation = s;
  for (const auto& o : setting_options()) validate(o, o.get(r));
}

std::string apply_catalog_settings(RunSettings& s, const CatalogEntry& entry, const std::set<std::string>& keep,
                                   const CatalogVariant* variant) {
  std::string note;
  // The case's table, then the variant's, each key checked the same way:
  // a key in both takes the variant's value (and is noted once, as that).
  auto apply = [&](const std::map<std::string, SettingValue>& options, const std::string& where,
                   const std::map<std::string, SettingValue>* overridden) {
    for (const auto& [key, value] : options) {
      const SettingOption* o = find_setting_option(key);
      if (!o) throw std::runtime_error(entry.file + ": " + where + key + " is not a run option");
      if (!o->from_catalog) throw std::runtime_error(entry.file + ": " + where + key + " is not set by the catalog");
      if (keep.count(key) || (overridden && overridden->count(key))) continue;
      try {
        o->set(s, value);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(entry.file + ": " + where + e.what());
      }
      note += (note.empty() ? "" : ", ") + key + " = " +
              (o->is_name ? std::get<std::string>(value) : std::to_string(std::get<double>(value)));
    }
  };
  apply(entry.solver_options, "[solver] ", variant ? &variant->solver_options : nullptr);
  if (variant) apply(variant->solver_options, "variant '" + variant->name + "' solver ", nullptr);
  return note;
}

void restore_settings(RunSettings& s, const format::Attributes& a, const std::string& path,
                      const std::map<std::string, SettingValue>& given, const std::set<std::string>& may_be_smaller) {
  for (const auto& o : setting_options()) {
    if (o.attribute.empty()) continue;
    SettingValue file_value;
    if (o.is_name) {
      const auto it = a.text.find(o.attribute);
      if (it == a.text.end()) throw std::runtime_error("cannot restart from '" + path + "': no attribute '" + o.attribute + "'");
      file_value = it->second;
    } else {
      const auto it = a.numbers.find(o.attribute);
      if (it != a.numbers.end()) file_value = it->second;
      else if (o.default_when_unrecorded) file_value = o.get(RunSettings{});
      else throw std::runtime_error("cannot restart from '" + path + "': no attribute '" + o.attribute + "'");
    }
    if (const auto g = given.find(o.name); g != given.end() && !(g->second == file_value)) {
      // A smaller value of an option in 'may_be_smaller' is the one change
      // a restart allows (a last good state's --cfl).
      const bool smaller = may_be_smaller.count(o.name) && !o.is_name &&
                           std::get<double>(g->second) < std::get<double>(file_value);
      if (!smaller)
        throw std::invalid_argument("--" + o.name + " differs from the restart file's value; a restarted run keeps "
                                    "the case and scheme of the run it continues" +
                                    (may_be_smaller.count(o.name) ? std::string(" (but for a smaller --") + o.name + ")"
                                                                  : std::string()));
    }
    o.set(s, file_value);
  }
}

void add_settings_attributes(const RunSettings& s, format::Attributes& a) {
  for (const auto& o : setting_options()) {
    if (o.attribute.empty()) continue;
    const SettingValue v = o.get(s);
    if (o.is_name) a.text[o.attribute] = std::get<std::string>(v);
    else a.numbers[o.attribute] = std::get<double>(v);
  }
}

} // namespace sphsw
