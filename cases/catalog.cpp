#include "cases/catalog.hpp"

// toml++ 3.3 (Debian 12) installs toml++/toml.h; later releases toml++/toml.hpp.
#if __has_include(<toml++/toml.hpp>)
#include <toml++/toml.hpp>
#else
#include <toml++/toml.h>
#endif

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace sphsw {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw std::runtime_error("catalog file " + file + ": " + what);
}

// A value as a message shows it: its TOML kind and text, as toml++ writes
// it ("the string '0.05'", "the number nan"), so that a wrong type is
// plain to see.
std::string shown(const toml::node& n) {
  std::ostringstream text;
  n.visit([&text](const auto& v) {
    if constexpr (toml::is_value<decltype(v)>) text << v;
  });
  switch (n.type()) {
  case toml::node_type::string: return "the string " + text.str();
  case toml::node_type::integer: return "the integer " + text.str();
  case toml::node_type::floating_point: return "the number " + text.str();
  case toml::node_type::boolean: return "the boolean " + text.str();
  case toml::node_type::table: return "a table";
  case toml::node_type::array: return "an array";
  default: return "the date or time " + text.str();
  }
}

// Every value is read by its exact TOML type: toml++'s value<T>() and
// value_or() convert between some types and fall back to a default for
// others, so that alpha = "0.05" read as nothing ran at alpha 0, and
// expected_failure = 1 read as no expected failure. 'where' names the table
// and the key ("[run] days", "variant 'a': alpha").

// A TOML integer or float, finite (TOML has nan and inf, which would reach
// the run and `sphsw cases --json` as values no JSON reader takes).
double finite_number(const toml::node* n, const std::string& where, const std::string& file) {
  if (!n) fail(file, "missing " + where + " (a number)");
  if (!n->is_integer() && !n->is_floating_point()) fail(file, where + " must be a number, got " + shown(*n));
  const double d = *n->value<double>();
  if (!std::isfinite(d)) fail(file, where + " must be a finite number, got " + shown(*n));
  return d;
}

std::vector<double> finite_numbers(const toml::node* n, const std::string& where, const std::string& file) {
  if (!n) fail(file, "missing " + where + " (an array of numbers)");
  const auto* a = n->as_array();
  if (!a) fail(file, where + " must be an array of numbers, got " + shown(*n));
  std::vector<double> out;
  for (const auto& e : *a) out.push_back(finite_number(&e, where + " (every element)", file));
  return out;
}

std::string text(const toml::node* n, const std::string& where, const std::string& file) {
  if (!n) fail(file, "missing " + where + " (a string)");
  const auto* s = n->as_string();
  if (!s) fail(file, where + " must be a string, got " + shown(*n));
  return s->get();
}

bool flag(const toml::node* n, const std::string& where, const std::string& file) {
  if (!n) fail(file, "missing " + where + " (true or false)");
  const auto* b = n->as_boolean();
  if (!b) fail(file, where + " must be true or false, got " + shown(*n));
  return b->get();
}

// A particle count: a TOML integer of at least 642 (the smallest set the
// solver takes, run_settings.cpp).
std::size_t particle_count(const toml::node& n, const std::string& where, const std::string& file) {
  const auto* i = n.as_integer();
  if (!i || i->get() < 642) fail(file, where + " holds particle counts, whole numbers >= 642; got " + shown(n));
  return static_cast<std::size_t>(i->get());
}

// Output days: increasing, each in (0, days]. An output day past the run
// length was dropped by sphsw run, and a repeated one made a file that
// validate score refuses.
void check_output_days(const std::vector<double>& output_days, double days, const std::string& where,
                       const std::string& file) {
  for (std::size_t i = 0; i < output_days.size(); ++i) {
    if (!(output_days[i] > 0 && output_days[i] <= days))
      fail(file, where + " must lie in (0, days = " + std::to_string(days) + "], got " + std::to_string(output_days[i]));
    if (i > 0 && !(output_days[i] > output_days[i - 1]))
      fail(file, where + " must be strictly increasing, got " + std::to_string(output_days[i - 1]) + " then " +
                     std::to_string(output_days[i]));
  }
}

ReferenceKind reference_kind(const std::string& s, const std::string& file) {
  if (s == "analytic") return ReferenceKind::analytic;
  if (s == "spectral") return ReferenceKind::spectral;
  if (s == "unavailable") return ReferenceKind::unavailable;
  fail(file, "reference kind must be analytic, spectral or unavailable, got '" + s + "'");
}

// W1..W7 first, in number order, then the others alphabetically.
bool catalog_order(const CatalogEntry& a, const CatalogEntry& b) {
  auto key = [](const std::string& id) {
    const bool w = id.size() >= 2 && id[0] == 'W' && std::isdigit(static_cast<unsigned char>(id[1]));
    return std::pair<int, std::string>(w ? 0 : 1, id);
  };
  return key(a.id) < key(b.id);
}

} // namespace

std::string reference_kind_name(ReferenceKind k) {
  switch (k) {
  case ReferenceKind::analytic: return "analytic";
  case ReferenceKind::spectral: return "spectral";
  case ReferenceKind::unavailable: return "unavailable";
  }
  return "?";
}

namespace {

// An installed program (cmake --install build --prefix P puts it in P/bin)
// reads the catalog installed beside it, P/share/sphsw/cases, wherever P is
// (the prefix given at install time need not be the configured one).
std::string installed_catalog_beside_program() {
#ifdef SPHSW_INSTALLED_CATALOG_RELATIVE
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  const fs::path dir = exe.parent_path().parent_path() / SPHSW_INSTALLED_CATALOG_RELATIVE;
  if (exe.parent_path().filename() == "bin" && fs::is_directory(dir, ec)) return dir.string();
#endif
  return "";
}

} // namespace

std::string catalog_directory() {
  if (const char* env = std::getenv("SPHSW_CATALOG_DIR"); env && *env) return env;
  if (std::string installed = installed_catalog_beside_program(); !installed.empty()) return installed;
#ifdef SPHSW_SOURCE_CATALOG_DIR
  if (fs::is_directory(SPHSW_SOURCE_CATALOG_DIR)) return SPHSW_SOURCE_CATALOG_DIR;
#endif
#ifdef SPHSW_INSTALLED_CATALOG_DIR
  return SPHSW_INSTALLED_CATALOG_DIR;
#else
  return "cases";
#endif
}

namespace {

// A [solver] table (the case's) or a variant's `solver = {...}`: option
// names to numbers or names (the solver checks them against its option
// table when it applies them, run_settings.cpp).
// 'variant' names the variant's entry in the messages (empty: the case's).
std::map<std::string, SettingValue> solver_table(const toml::table& so, const std::string& variant,
                                                 const std::string& path) {
  const std::string where = variant.empty() ? "[solver] " : "variant '" + variant + "': solver ";
  std::map<std::string, SettingValue> options;
  for (const auto& [k, v] : so) {
    const std::string key(k.str());
    if (v.is_integer() || v.is_floating_point()) options[key] = finite_number(&v, where + key, path);
    else if (const auto* name = v.as_string()) options[key] = name->get();
    else fail(path, (variant.empty() ? "" : "variant '" + variant + "': ") + "solver option '" + key +
                        "' must be a number or a name, got " + shown(v));
  }
  return options;
}

// A [spectral] table (the case's) or a variant's `spectral = {...}`: the
// dissipation and its coefficient, and the default time scheme.
CatalogSpectral spectral_settings(const toml::table& sp, const std::string& where, const std::string& path,
                                  const CatalogSpectral& base = {}) {
  CatalogSpectral s = base;
  s.supported = true;
  if (const auto* d = sp.get("dissipation")) {
    s.dissipation = text(d, where + " dissipation", path);
    s.coefficient = 0;
  }
  if (s.dissipation == "diffusion") {
    if (sp.get("coefficient") || base.dissipation != "diffusion")
      s.coefficient = finite_number(sp.get("coefficient"), where + " coefficient", path);
    if (!(s.coefficient > 0)) fail(path, where + " coefficient must be positive");
  } else if (s.dissipation != "none" && s.dissipation != "stswm-hyperdiffusion") {
    fail(path, where + " dissipation must be none, stswm-hyperdiffusion or diffusion, got '" + s.dissipation + "'");
  } else if (const auto* k = sp.get("coefficient")) {
    fail(path, where + " coefficient applies to dissipation = \"diffusion\" only, got " + shown(*k) +
                   " with dissipation '" + s.dissipation + "'");
  }
  if (const auto* scheme = sp.get("scheme")) {
    s.scheme = text(scheme, where + " scheme", path);
    if (s.scheme != "si-leapfrog" && s.scheme != "rk4")
      fail(path, where + " scheme must be si-leapfrog or rk4, got '" + s.scheme + "'");
  }
  return s;
}

} // namespace

CatalogEntry load_catalog_file(const std::string& path) {
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    fail(path, std::string(e.description()) + " at line " + std::to_string(e.source().begin.line));
  }
  CatalogEntry c;
  c.file = path;
  c.id = text(t.get("id"), "id", path);
  c.title = text(t.get("title"), "title", path);
  c.source = text(t.get("source"), "source", path);

  const auto* phys = t["physics"].as_table();
  if (!phys) fail(path, "missing [physics]");
  c.terms.momentum = flag(phys->get("momentum"), "[physics] momentum", path);
  c.terms.coriolis = flag(phys->get("coriolis"), "[physics] coriolis", path);
  c.terms.topography = flag(phys->get("topography"), "[physics] topography", path);
  if (const auto* forcing = phys->get("forcing")) {
    if (!forcing->is_boolean()) fail(path, "[physics] 'forcing' must be a boolean, got " + shown(*forcing));
    c.terms.forcing = forcing->as_boolean()->get();
  }
  if (c.terms.forcing && !c.terms.momentum)
    fail(path, "[physics] forcing = true needs momentum = true (the source terms act on the full equations)");

  if (const auto* par = t["parameters"].as_table())
    for (const auto& [k, v] : *par)
      c.parameters[std::string(k.str())] = finite_number(&v, "[parameters] " + std::string(k.str()), path);

  const auto* run = t["run"].as_table();
  if (!run) fail(path, "missing [run]");
  c.days = finite_number(run->get("days"), "[run] days", path);
  if (!(c.days > 0)) fail(path, "[run] days must be positive");
  c.output_days = finite_numbers(run->get("output_days"), "[run] output_days", path);
  check_output_days(c.output_days, c.days, "[run] output_days", path);

  const auto* ref = t["reference"].as_table();
  if (!ref) fail(path, "missing [reference]");
  c.reference = reference_kind(text(ref->get("kind"), "[reference] kind", path), path);
  if (c.reference == ReferenceKind::unavailable) {
    if (ref->get("reason")) c.unavailable_reason = text(ref->get("reason"), "[reference] reason", path);
    if (c.unavailable_reason.empty()) fail(path, "an unavailable case needs reference.reason");
  }

  const auto* ladder = t["resolution"]["ladder"].as_array();
  if (!ladder) fail(path, "missing [resolution] ladder (an array of particle counts)");
  for (const auto& n : *ladder) c.ladder.push_back(particle_count(n, "[resolution] ladder", path));
  if (c.ladder.empty() || !std::is_sorted(c.ladder.begin(), c.ladder.end()))
    fail(path, "resolution.ladder must be a non-empty increasing list");

  if (const auto* th = t["thresholds"].as_table()) {
    for (const auto& [k, v] : *th) {
      const std::string key(k.str());
      if (key == "expected_failure") {
        // The reason is the mark: a number or a boolean says nothing.
        c.thresholds.expected_failure = text(&v, "[thresholds] expected_failure (why the case is expected to fail)", path);
        if (c.thresholds.expected_failure.empty())
          fail(path, "[thresholds] expected_failure must say why the case is expected to fail, got an empty string");
      } else if (key == "particles") {
        // The campaign applies the limits to runs at exactly this N: a count
        // off the ladder is never run, and the gate would never close.
        c.thresholds.particles = particle_count(v, "[thresholds] particles", path);
        if (std::find(c.ladder.begin(), c.ladder.end(), c.thresholds.particles) == c.ladder.end()) {
          std::string ladder_text;
          for (const auto n : c.ladder) ladder_text += (ladder_text.empty() ? "" : ", ") + std::to_string(n);
          fail(path, "[thresholds] particles = " + std::to_string(c.thresholds.particles) +
                         " is not on [resolution] ladder (" + ladder_text + "): the thresholds would judge no run");
        }
      } else {
        c.thresholds.limits[key] = finite_number(&v, "[thresholds] " + key, path);
      }
    }
  }

  if (const auto* sat = t["saturates"].as_table()) {
    for (const auto& [k, v] : *sat) {
      const std::string method(k.str());
      if (method != "sph" && method != "spectral") fail(path, "[saturates] keys are sph and spectral, got '" + method + "'");
      const auto* why = v.as_string();
      if (!why || why->get().empty()) fail(path, "[saturates] " + method + " must say why, as text");
      c.saturates[method] = why->get();
    }
  }

  if (const auto* so = t["solver"].as_table()) c.solver_options = solver_table(*so, "", path);

  if (const auto* sp = t["spectral"].as_table()) {
    c.spectral = spectral_settings(*sp, "[spectral]", path);
    if (!c.terms.momentum) fail(path, "[spectral]: the spectral model solves the full equations, not advection only");
    if (c.terms.forcing) fail(path, "[spectral]: the spectral model has no source terms (forcing = true)");
  }

  if (const auto* vars = t["variants"].as_array()) {
    for (const auto& node : *vars) {
      const auto* vt = node.as_table();
      if (!vt) fail(path, "[[variants]] entries must be tables");
      CatalogVariant v;
      v.name = text(vt->get("name"), "[[variants]] name", path);
      const std::string where = "[[variants]] '" + v.name + "': ";
      if (const auto* a = vt->get("alpha")) v.options.alpha = finite_number(a, where + "alpha", path);
      if (const auto* p = vt->get("perturbed")) v.options.perturbed = flag(p, where + "perturbed", path);
      if (const auto* params = (*vt)["parameters"].as_table()) {
        for (const auto& [k, value] : *params) {
          const std::string key(k.str());
          if (!c.parameters.count(key))
            fail(path, "variant '" + v.name + "' sets parameter '" + key + "', which [parameters] does not have");
          v.parameters[key] = finite_number(&value, where + "parameters " + key, path);
        }
      } else if ((*vt)["parameters"]) {
        fail(path, "variant '" + v.name + "': parameters must be a table, e.g. parameters = { u0 = 1.0 }");
      }
      // alpha and perturbed cannot tell it from the case's other variants
      if (!v.parameters.empty()) v.options.variant = v.name;
      if ((*vt)["judged"]) {
        // as_boolean, not value<bool>: the latter takes 1 for true
        const auto* judged = (*vt)["judged"].as_boolean();
        if (!judged) fail(path, "variant '" + v.name + "': judged must be true or false");
        v.judged = judged->get();
      }
      v.days = vt->get("days") ? finite_number(vt->get("days"), where + "days", path) : c.days;
      if (!(v.days > 0)) fail(path, where + "days must be positive");
      v.output_days = vt->get("output_days") ? finite_numbers(vt->get("output_days"), where + "output_days", path)
                                             : c.output_days;
      // The case's output days past a variant's shorter run are as wrong as its own.
      check_output_days(v.output_days, v.days, where + "output_days", path);
      v.reference = vt->get("reference") ? reference_kind(text(vt->get("reference"), where + "reference", path), path)
                                         : c.reference;
      if ((*vt)["spectral"]) {
        const auto* vs = (*vt)["spectral"].as_table();
        if (!vs) fail(path, "variant '" + v.name + "': spectral must be a table, e.g. spectral = { dissipation = \"none\" }");
        if (!c.spectral.supported) fail(path, "variant '" + v.name + "' sets spectral settings, but the case has no [spectral]");
        v.spectral = spectral_settings(*vs, "variant '" + v.name + "' spectral", path, c.spectral);
      }
      if ((*vt)["solver"]) {
        const auto* vs = (*vt)["solver"].as_table();
        if (!vs) fail(path, "variant '" + v.name + "': solver must be a table, e.g. solver = { diffusion = 1.0e5 }");
        v.solver_options = solver_table(*vs, v.name, path);
      }
      c.variants.push_back(std::move(v));
    }
  }
  if (c.available() && c.variants.empty()) fail(path, "an available case needs at least one [[variants]]");
  return c;
}

std::string CatalogVariant::slug() const {
  std::string s;
  if (options.alpha) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "alpha%.4g", *options.alpha);
    s = buf;
  }
  if (options.perturbed) s += std::string(s.empty() ? "" : "_") + "perturbed" + (*options.perturbed ? "1" : "0");
  if (!s.empty() && parameters.empty()) return s;
  if (!s.empty()) s += '_';
  bool run = false;
  for (const unsigned char ch : name) {
    const bool keep = std::isalnum(ch) || ch == '.' || ch == '=' || ch == '-';
    if (keep) s += static_cast<char>(ch);
    else if (!run) s += '_';
    run = !keep;
  }
  return s;
}

bool CatalogVariant::matches(const CaseOptions& resolved) const {
  if (resolved.variant) return *resolved.variant == name;
  if (!parameters.empty()) return false; // selected by name only
  if (options.alpha && resolved.alpha != options.alpha) return false;
  if (options.perturbed && resolved.perturbed != options.perturbed) return false;
  return true;
}

const CatalogVariant* CatalogEntry::variant_of(const CaseOptions& resolved) const {
  for (const auto& v : variants)
    if (v.matches(resolved)) return &v;
  return nullptr;
}

CatalogEntry CatalogEntry::with_variant(CaseOptions& options) const {
  CatalogEntry e = *this;
  if (!options.variant) return e;
  const CatalogVariant* v = nullptr;
  std::string known;
  for (const auto& x : variants) {
    if (x.name == *options.variant) v = &x;
    known += (known.empty() ? "'" : ", '") + x.name + "'";
  }
  if (!v) throw std::invalid_argument("case " + id + " has no variant '" + *options.variant + "' (variants: " + known + ")");
  if (v->options.alpha) {
    if (options.alpha && *options.alpha != *v->options.alpha)
      throw std::invalid_argument("--alpha contradicts variant '" + v->name + "' of " + id);
    options.alpha = v->options.alpha;
  }
  if (v->options.perturbed) {
    if (options.perturbed && *options.perturbed != *v->options.perturbed)
      throw std::invalid_argument("--perturbed contradicts variant '" + v->name + "' of " + id);
    options.perturbed = v->options.perturbed;
  }
  for (const auto& [k, x] : v->parameters) e.parameters[k] = x;
  return e;
}

std::vector<CatalogEntry> load_catalog(const std::string& directory) {
  if (!fs::is_directory(directory)) throw std::runtime_error("catalog directory " + directory + " does not exist");
  std::vector<CatalogEntry> all;
  for (const auto& e : fs::directory_iterator(directory))
    if (e.is_regular_file() && e.path().extension() == ".toml") all.push_back(load_catalog_file(e.path().string()));
  std::sort(all.begin(), all.end(), catalog_order);
  for (std::size_t i = 1; i < all.size(); ++i)
    if (all[i].id == all[i - 1].id) throw std::runtime_error("catalog: case " + all[i].id + " defined twice");
  return all;
}

CatalogEntry catalog_entry(const std::string& id, const std::string& directory) {
  std::string want = id, known;
  for (auto& ch : want) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  for (auto& entry : load_catalog(directory)) {
    if (entry.id == want) return entry;
    known += (known.empty() ? "" : ", ") + entry.id;
  }
  throw std::invalid_argument("unknown case '" + id + "' (known: " + known + ")");
}

} // namespace sphsw
