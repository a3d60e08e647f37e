// A run as the command line asks for it (RunRequest) and as it resolves
// (ResolvedRun): the case and its parameters; the settings from the option
// table's defaults, the catalog's [solver] table or the restart file, and
// the command line; the run length and output days; and the checkpoint a
// --resume continues, checked against the command (run_identity).
#pragma once

#include "cases/case.hpp"
#include "solver/output/restart_file.hpp"
#include "solver/run/run_settings.hpp"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sphsw {

// Parses "1,2,5" into numbers; throws std::invalid_argument naming 'option'.
std::vector<double> parse_number_list(const std::string& text, const std::string& option);

// What the command line asks for; the settings are given as text by option
// name (setting_options()).
struct RunRequest {
  std::string case_id, out, output_days, restart, variant;
  std::string alpha, days; // numbers, parsed and checked by parse_number (run_settings.hpp)
  std::string checkpoint_every; // days
  std::string scheme; // --scheme: a preset of scheme_presets.hpp; empty: the default
  bool resume = false;
  bool perturbed = false, quiet = false;
  std::map<std::string, std::string> given;
};

// The run the request resolves to.
struct ResolvedRun {
  std::unique_ptr<Case> test_case;
  RunSettings settings;
  std::optional<RestartFile> restart;
  double start_day = 0, days = 0;
  std::vector<double> output_days;
  std::string catalog_note; // the catalog's [solver] settings applied, if any
  // The scheme preset the settings start from (a restart: its file's) and
  // the scheme options that depart from it ("none", or "eta=1, cfl=0.2").
  std::string scheme, scheme_departures;
  double checkpoint_every = 0; // days; 0: none
  std::string checkpoint;      // OUT.checkpoint
  std::optional<RestartFile> resume; // the checkpoint a --resume continues
};

// The case, settings (defaults < --scheme preset < catalog [solver] <
// command line; a restart's from its file), run length and output days of
// a request; throws
// std::invalid_argument (a usage error) or std::runtime_error (a file).
ResolvedRun resolve(const RunRequest& r);

// What a checkpoint must have been made by for --resume to continue it:
// the case and its parameters, the scheme preset, every option of the table, the run length,
// the output days, the restart it began from and the checkpoint interval,
// as "key=value" lines (not the rank count: runs are bitwise the same at
// any).
std::string run_identity(const ResolvedRun& run, const RunRequest& r);

// --resume: the checkpoint, if there is one, checked against this command
// (run.resume is set); throws std::invalid_argument naming what differs.
void load_checkpoint(ResolvedRun& run, const RunRequest& r);

} // namespace sphsw
