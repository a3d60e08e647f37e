// Named schemes: each a documented set of the option table's values
// (run_settings.hpp), so that a run file and a report say which method a
// figure belongs to. A run's settings are, in order of precedence, the
// options' defaults, then its preset, then the catalog's [solver] table,
// then the command line (run_request.cpp resolve()). The run file records
// the preset (attribute `scheme`) and every scheme option that departs from
// it (`scheme_departures`), so a figure of "paper" with a changed --eta
// says so. docs/design/method.md describes each scheme.
#pragma once

#include "solver/run/run_settings.hpp"

#include <string>
#include <utility>
#include <vector>

namespace sphsw {

struct SchemePreset {
  std::string name;    // --scheme NAME
  std::string summary; // one line for --help and docs
  // Option name -> value as on the command line; the options not listed
  // keep their defaults.
  std::vector<std::pair<std::string, std::string>> settings;
};

// Every preset, the default first.
const std::vector<SchemePreset>& scheme_presets();
// By name; nullptr if none.
const SchemePreset* find_scheme_preset(const std::string& name);
// The preset's name list, "remapped | paper | summation".
std::string scheme_preset_names();
// The default preset's name (the options' defaults).
const std::string& default_scheme_preset();

// Sets the preset's options (each checked by the option table).
void apply_scheme_preset(RunSettings& s, const SchemePreset& preset);

// The scheme options of 's' that differ from the preset's values, as
// "eta=1, cfl=0.2", or "none". Not the resolution (--particles) or the
// diagnostics' interval, which are no part of a scheme.
std::string scheme_departures(const RunSettings& s, const SchemePreset& preset);

} // namespace sphsw
