// The settings of a run and the table of its options, each declared once:
// its name (--name on the command line, the key in a catalog [solver]
// table), the run-file attribute it is recorded as, its help, its range and
// the member it sets. The defaults are the members' initialisers
// (SimulationSettings, SchemeOptions, RunSchedule). The table drives the
// command line (solver/cli/run_command.cpp), the catalog's [solver]
// override, a restart's agreement with the file it continues, the
// attributes of the run file, and the range checks of Simulation.
#pragma once

#include "cases/catalog.hpp"
#include "solver/file_contract/field_file.hpp"
#include "solver/run/run_driver.hpp"
#include "solver/simulation/simulation.hpp"

#include <functional>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace sphsw {

struct RunSettings {
  SimulationSettings simulation;
  int diagnostics_every = RunSchedule{}.diagnostics_every; // steps between diagnostics rows
};

// The allowed values of a number option.
struct NumberRange {
  double low = -std::numeric_limits<double>::infinity(), high = std::numeric_limits<double>::infinity();
  bool low_open = false, high_open = false;
  bool whole = false; // whole numbers only
};

// Checks x against the range: finite, whole if asked, within the bounds;
// else std::invalid_argument with one line naming --name and the range.
void check_number(const std::string& name, const NumberRange& range, double x);
// The number of a command-line word ("1.5", "nan", "1e400", "abc"): throws
// std::invalid_argument naming --name unless the whole word is a number.
double parse_number(const std::string& name, const std::string& text);
// Both: the word as a number in the range.
double parse_number(const std::string& name, const std::string& text, const NumberRange& range);

// The ranges of the run's numbers that are not settings of the scheme
// (alpha's is the case's, [0, pi], checked by the case).
namespace run_ranges {
// Days of a run, and between checkpoints: the catalog's longest run is 40
// days; 1e4 days (27 years) is far beyond any test case and catches a typo.
inline constexpr NumberRange days{0.0, 1e4, true, false};
inline constexpr NumberRange checkpoint_every{0.0, 1e4, true, false};
} // namespace run_ranges

struct SettingOption {
  std::string name;      // "viscosity-beta": --viscosity-beta, [solver] viscosity-beta
  std::string alias;     // a short command-line form ("-N"), may be empty
  std::string attribute; // "viscosity_beta"; empty: not recorded (the results do not depend on it)
  std::string help;
  bool from_catalog = true;  // a catalog's [solver] table may set it
  // Run files made before the option existed have no attribute for it and
  // ran with its default: a restart of one takes the default (empty: the
  // attribute is required).
  bool default_when_unrecorded = false;
  bool is_name = false;      // its values are names (text), else numbers
  NumberRange range;         // numbers only
  std::function<SettingValue(const RunSettings&)> get;
  std::function<void(RunSettings&, const SettingValue&)> assign; // unchecked; use set()

  // Checks the value (a name known to the option, a number in range; one
  // line naming --name, std::invalid_argument) and assigns it.
  void set(RunSettings& s, const SettingValue& value) const;
  // The value of a command-line word ("1.5", "balsara"); throws as set().
  SettingValue parse(const std::string& text) const;
  // The value as the command line and the catalog note print it.
  std::string text(const RunSettings& s) const;
};

// Every option, in the order of --help.
const std::vector<SettingOption>& setting_options();
// By name; nullptr if none.
const SettingOption* find_setting_option(const std::string& name);

// Checks every option's value (sphsw run does, before it builds the
// Simulation: the simulation floor sits below this table).
void check_settings(const SimulationSettings& s);

// Applies a catalog entry's [solver] table and then, if given, its
// variant's `solver = {...}` (a key in both: the variant's value), except
// the options in 'keep' (given on the command line, which overrides both);
// returns what it set ("eta = 1.000000"), or an empty string. Throws
// std::runtime_error naming the catalog file for a key that is no option
// or not one the catalog may set.
std::string apply_catalog_settings(RunSettings& s, const CatalogEntry& entry, const std::set<std::string>& keep = {},
                                   const CatalogVariant* variant = nullptr);

// A restart continues the run of 'attributes': every recorded option takes
// the file's value. An option in 'given' (name -> value) must agree with
// it, or for an option named in 'may_be_smaller' be smaller than it;
// otherwise std::invalid_argument. Throws std::runtime_error if an
// attribute is missing.
void restore_settings(RunSettings& s, const format::Attributes& attributes, const std::string& path,
                      const std::map<std::string, SettingValue>& given,
                      const std::set<std::string>& may_be_smaller = {});

// The recorded options as run-file attributes.
void add_settings_attributes(const RunSettings& s, format::Attributes& attributes);

} // namespace sphsw
