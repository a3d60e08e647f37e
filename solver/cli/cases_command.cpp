// sphsw cases: the catalog (cases/*.toml) as a table, or as JSON for
// machines: every field of every entry as cases/catalog.cpp reads it (the
// validation layer's one way to the catalog; docs/user/cases.md lists the keys).
#include "solver/cli/commands.hpp"

#include "cases/catalog.hpp"
#include "solver/file_contract/json_text.hpp"

#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <variant>

namespace sphsw::cli {

namespace {

struct CasesOptions {
  bool json = false;
  std::string directory;
};

using format::json_number;
using format::json_string;

template <class T, class F>
std::string json_array(const std::vector<T>& items, F&& each) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + each(items[i]);
  return out + "]";
}

// A [solver] table or a variant's: {"eta": 1, "kernel": "wendland-c2"}.
std::string solver_json(const std::map<std::string, SettingValue>& options) {
  std::string s = "{";
  for (const auto& [k, v] : options) {
    s += (s.size() > 1 ? ", " : "") + json_string(k) + ": " +
         (std::holds_alternative<double>(v) ? json_number(std::get<double>(v)) : json_string(std::get<std::string>(v)));
  }
  return s + "}";
}

std::string spectral_json(const CatalogSpectral& s) {
  return "{\"dissipation\": " + json_string(s.dissipation) + ", \"coefficient\": " + json_number(s.coefficient) +
         ", \"scheme\": " + json_string(s.scheme) + "}";
}

std::string to_json(const std::vector<CatalogEntry>& catalog) {
  std::ostringstream o;
  o << "[\n";
  for (std::size_t i = 0; i < catalog.size(); ++i) {
    const auto& c = catalog[i];
    o << "  {\"id\": " << json_string(c.id) << ", \"title\": " << json_string(c.title)
      << ", \"source\": " << json_string(c.source) << ", \"file\": " << json_string(c.file)
      << ",\n   \"reference\": " << json_string(reference_kind_name(c.reference))
      << ", \"available\": " << (c.available() ? "true" : "false");
    if (!c.available()) o << ", \"reason\": " << json_string(c.unavailable_reason);
    o << ",\n   \"physics\": {\"momentum\": " << (c.terms.momentum ? "true" : "false")
      << ", \"coriolis\": " << (c.terms.coriolis ? "true" : "false")
      << ", \"topography\": " << (c.terms.topography ? "true" : "false")
      << ", \"forcing\": " << (c.terms.forcing ? "true" : "false") << "}";
    o << ",\n   \"parameters\": {";
    bool first_parameter = true;
    for (const auto& [k, v] : c.parameters) {
      o << (first_parameter ? "" : ", ") << json_string(k) << ": " << json_number(v);
      first_parameter = false;
    }
    o << "}";
    o << ",\n   \"days\": " << json_number(c.days)
      << ", \"output_days\": " << json_array(c.output_days, json_number)
      << ", \"ladder\": " << json_array(c.ladder, [](std::size_t n) { return std::to_string(n); });
    o << ",\n   \"variants\": " << json_array(c.variants, [](const CatalogVariant& v) {
      std::string s = "{\"name\": " + json_string(v.name) + ", \"slug\": " + json_string(v.slug());
      if (v.options.alpha) s += ", \"alpha\": " + json_number(*v.options.alpha);
      if (v.options.perturbed) s += std::string(", \"perturbed\": ") + (*v.options.perturbed ? "true" : "false");
      if (!v.parameters.empty()) {
        s += ", \"parameters\": {";
        bool first_p = true;
        for (const auto& [k, x] : v.parameters) {
          s += (first_p ? "" : ", ") + json_string(k) + ": " + json_number(x);
          first_p = false;
        }
        s += "}";
      }
      if (!v.judged) s += ", \"judged\": false";
      if (v.spectral) s += ", \"spectral\": " + spectral_json(*v.spectral);
      if (!v.solver_options.empty()) s += ", \"solver\": " + solver_json(v.solver_options);
      s += ", \"days\": " + json_number(v.days) + ", \"output_days\": " + json_array(v.output_days, json_number);
      return s + ", \"reference\": " + json_string(reference_kind_name(v.reference)) + "}";
    });
    o << ",\n   \"thresholds\": {";
    bool first = true;
    if (c.thresholds.particles) {
      o << "\"particles\": " << c.thresholds.particles;
      first = false;
    }
    for (const auto& [k, v] : c.thresholds.limits) {
      o << (first ? "" : ", ") << json_string(k) << ": " << json_number(v);
      first = false;
    }
    if (!c.thresholds.expected_failure.empty())
      o << (first ? "" : ", ") << "\"expected_failure\": " << json_string(c.thresholds.expected_failure);
    o << "},\n   \"solver\": " << solver_json(c.solver_options);
    o << ",\n   \"spectral\": " << (c.spectral.supported ? spectral_json(c.spectral) : "null");
    o << ",\n   \"saturates\": {";
    first = true;
    for (const auto& [method, why] : c.saturates) {
      o << (first ? "" : ", ") << json_string(method) << ": " << json_string(why);
      first = false;
    }
    o << "}";
    o << "}" << (i + 1 < catalog.size() ? "," : "") << "\n";
  }
  o << "]\n";
  return o.str();
}

std::string to_table(const std::vector<CatalogEntry>& catalog) {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%-4s  %-11s  %-66s  %s\n", "id", "reference", "title", "variants");
  o << line;
  for (const auto& c : catalog) {
    std::string variants;
    for (const auto& v : c.variants) {
      variants += (variants.empty() ? "" : ", ") + v.name;
      if (v.reference != c.reference) variants += " (" + reference_kind_name(v.reference) + ")";
    }
    if (c.variants.size() == 1 && c.variants[0].name == "default") variants = "-";
    std::snprintf(line, sizeof line, "%-4s  %-11s  %-66s  %s\n", c.id.c_str(), reference_kind_name(c.reference).c_str(),
                  c.title.c_str(), c.available() ? variants.c_str() : "-");
    o << line;
    if (!c.available()) o << "      unavailable: " << c.unavailable_reason << "\n";
  }
  return o.str();
}

int list_cases(const CasesOptions& o) {
  const auto catalog = load_catalog(o.directory.empty() ? catalog_directory() : o.directory);
  std::cout << (o.json ? to_json(catalog) : to_table(catalog));
  return 0;
}

} // namespace

Command add_cases_command(CLI::App& app, int, const char* const*) {
  auto o = std::make_shared<CasesOptions>();
  auto* sub = app.add_subcommand("cases", "List the case catalog: id, title, reference kind, variants.");
  sub->add_flag("--json", o->json, "Print the catalog as JSON");
  sub->add_option("--catalog", o->directory, "Catalog directory (default: $SPHSW_CATALOG_DIR or the built-in one)");
  return [o] { return list_cases(*o); };
}

} // namespace sphsw::cli
