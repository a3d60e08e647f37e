#include "cases/catalog.hpp"

// toml++ 3.3 (Debian 12) installs toml++/toml.h; later releases toml++/toml.hpp.
#if __has_include(<toml++/toml.hpp>)
#include <toml++/toml.hpp>
#else
#include <toml++/toml.h>
#endif

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace sphsw {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw std::runtime_error("catalog file " + file + ": " + what);
}

std::string required_string(const toml::table& t, const std::string& key, const std::string& file) {
  const auto v = t[key].value<std::string>();
  if (!v) fail(file, "missing or non-string '" + key + "'");
  return *v;
}

template <class View>
double number(const View& n, const std::string& key, const std::string& file) {
  if (const auto d = n.template value<double>()) return *d; // integers convert too
  fail(file, "'" + key + "' must be a number");
}

template <class View>
std::vector<double> number_array(const View& n, const std::string& key,
                                 const std::string& file) {
  const auto* a = n.as_array();
  if (!a) fail(file, "'" + key + "' must be an array of numbers");
  std::vector<double> out;
  for (const auto& e : *a) {
    const auto d = e.template value<double>();
    if (!d) fail(file, "'" + key + "' must hold numbers only");
    out.push_back(*d);
  }
  return out;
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

// A [spectral] table (the case's) or a variant's `spectral = {...}`: the
// dissipation and its coefficient, and the default time scheme.
CatalogSpectral spectral_settings(const toml::table& sp, const std::string& where, const std::string& path,
                                  const CatalogSpectral& base = {}) {
  CatalogSpectral s = base;
  s.supported = true;
  if (sp["dissipation"]) {
    s.dissipation = sp["dissipation"].value_or(std::string("none"));
    s.coefficient = 0;
  }
  if (s.dissipation == "diffusion") {
    if (sp["coefficient"] || base.dissipation != "diffusion")
      s.coefficient = number(sp["coefficient"], where + ".coefficient", path);
    if (!(s.coefficient > 0)) fail(path, where + ".coefficient must be positive");
  } else if (s.dissipation != "none" && s.dissipation != "stswm-hyperdiffusion") {
    fail(path, where + ".dissipation must be none, stswm-hyperdiffusion or diffusion, got '" + s.dissipation + "'");
  }
  if (sp["scheme"]) {
    s.scheme = sp["scheme"].value_or(std::string());
    if (s.scheme != "si-leapfrog" && s.scheme != "rk4")
      fail(path, where + ".scheme must be si-leapfrog or rk4, got '" + s.scheme + "'");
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
  c.id = required_string(t, "id", path);
  c.title = required_string(t, "title", path);
  c.source = required_string(t, "source", path);

  const auto* phys = t["physics"].as_table();
  if (!phys) fail(path, "missing [physics]");
  auto flag = [&](const char* key) {
    const auto v = (*phys)[key].value<bool>();
    if (!v) fail(path, std::string("[physics] needs boolean '") + key + "'");
    return *v;
  };
  c.terms.momentum = flag("momentum");
  c.terms.coriolis = flag("coriolis");
  c.terms.topography = flag("topography");
  if (const auto forcing = (*phys)["forcing"]) {
    // Strictly a boolean (value<bool>() would take 1 for true).
    if (!forcing.is_boolean()) fail(path, "[physics] 'forcing' must be a boolean");
    c.terms.forcing = *forcing.value<bool>();
  }
  if (c.terms.forcing && !c.terms.momentum)
    fail(path, "[physics] forcing = true needs momentum = true (the source terms act on the full equations)");

  if (const auto* par = t["parameters"].as_table())
    for (const auto& [k, v] : *par) {
      const auto d = v.value<double>();
      if (!d) fail(path, "parameter '" + std::string(k.str()) + "' must be a number");
      c.parameters[std::string(k.str())] = *d;
    }

  c.days = number(t["run"]["days"], "run.days", path);
  c.output_days = number_array(t["run"]["output_days"], "run.output_days", path);
  if (!(c.days > 0)) fail(path, "run.days must be positive");

  const auto* ref = t["reference"].as_table();
  if (!ref) fail(path, "missing [reference]");
  c.reference = reference_kind(required_string(*ref, "kind", path), path);
  if (c.reference == ReferenceKind::unavailable) {
    c.unavailable_reason = t["reference"]["reason"].value_or(std::string());
    if (c.unavailable_reason.empty()) fail(path, "an unavailable case needs reference.reason");
  }

  for (double n : number_array(t["resolution"]["ladder"], "resolution.ladder", path)) {
    if (!(n >= 642) || n != static_cast<double>(static_cast<std::size_t>(n)))
      fail(path, "resolution.ladder holds particle counts >= 642");
    c.ladder.push_back(static_cast<std::size_t>(n));
  }
  if (c.ladder.empty() || !std::is_sorted(c.ladder.begin(), c.ladder.end()))
    fail(path, "resolution.ladder must be a non-empty increasing list");

  if (const auto* th = t["thresholds"].as_table()) {
    for (const auto& [k, v] : *th) {
      const std::string key(k.str());
      if (key == "expected_failure") {
        c.thresholds.expected_failure = v.value_or(std::string());
      } else if (key == "particles") {
        c.thresholds.particles = static_cast<std::size_t>(v.value_or(0.0));
      } else {
        const auto d = v.value<double>();
        if (!d) fail(path, "threshold '" + key + "' must be a number");
        c.thresholds.limits[key] = *d;
      }
    }
  }

  if (const auto* sat = t["saturates"].as_table()) {
    for (const auto& [k, v] : *sat) {
      const std::string method(k.str());
      if (method != "sph" && method != "spectral") fail(path, "[saturates] keys are sph and spectral, got '" + method + "'");
      const auto why = v.value<std::string>();
      if (!why || why->empty()) fail(path, "[saturates] " + method + " must say why, as text");
      c.saturates[method] = *why;
    }
  }

  if (const auto* so = t["solver"].as_table())
    for (const auto& [k, v] : *so) {
      const std::string key(k.str());
      if (const auto d = v.value<double>()) c.solver_options[key] = *d;
      else if (const auto text = v.value<std::string>()) c.solver_options[key] = *text;
      else fail(path, "solver option '" + key + "' must be a number or a name");
    }

  if (const auto* sp = t["spectral"].as_table()) {
    c.spectral = spectral_settings(*sp, "spectral", path);
    if (!c.terms.momentum) fail(path, "[spectral]: the spectral model solves the full equations, not advection only");
    if (c.terms.forcing) fail(path, "[spectral]: the spectral model has no source terms (forcing = true)");
  }

  if (const auto* vars = t["variants"].as_array()) {
    for (const auto& node : *vars) {
      const auto* vt = node.as_table();
      if (!vt) fail(path, "[[variants]] entries must be tables");
      CatalogVariant v;
      v.name = required_string(*vt, "name", path);
      if (const auto a = (*vt)["alpha"].value<double>()) v.options.alpha = *a;
      if (const auto p = (*vt)["perturbed"].value<bool>()) v.options.perturbed = *p;
      if (const auto* params = (*vt)["parameters"].as_table()) {
        for (const auto& [k, value] : *params) {
          const std::string key(k.str());
          const auto d = value.value<double>();
          if (!d) fail(path, "variant '" + v.name + "': parameter '" + key + "' must be a number");
          if (!c.parameters.count(key))
            fail(path, "variant '" + v.name + "' sets parameter '" + key + "', which [parameters] does not have");
          v.parameters[key] = *d;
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
      v.days = (*vt)["days"].value_or(c.days);
      v.output_days = (*vt)["output_days"] ? number_array((*vt)["output_days"], "variants.output_days", path)
                                           : c.output_days;
      v.reference = (*vt)["reference"] ? reference_kind((*vt)["reference"].value_or(std::string()), path)
                                       : c.reference;
      if ((*vt)["spectral"]) {
        const auto* vs = (*vt)["spectral"].as_table();
        if (!vs) fail(path, "variant '" + v.name + "': spectral must be a table, e.g. spectral = { dissipation = \"none\" }");
        if (!c.spectral.supported) fail(path, "variant '" + v.name + "' sets spectral settings, but the case has no [spectral]");
        v.spectral = spectral_settings(*vs, "variant '" + v.name + "' spectral", path, c.spectral);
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
