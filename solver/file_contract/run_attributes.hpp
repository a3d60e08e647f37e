// The global attributes that name what a field file holds, written by one
// function for every writer (the SPH solver, the spectral model, the
// analytic reference writer), so that they name them alike
// (docs/user/file_contract.md, "Global attributes"): the case and its
// parameters, the method and resolution, and for a run its end.
#pragma once

#include "solver/file_contract/field_file.hpp"

#include <map>
#include <string>

namespace sphsw::format {

struct FileIdentity {
  std::string title;                        // e.g. "sphsw run: <case title>"
  std::string source;                       // the case's paper and section
  std::string case_id;                      // catalog id, "W2"
  std::map<std::string, double> parameters; // the case's, alpha and perturbed included
  std::string method;                       // sph | spectral | analytic
  std::string resolution;                   // N10242 | T42 | exact
};

// title, source, case, one number per parameter, method, resolution.
void add_identity(Attributes& attributes, const FileIdentity& identity);

// A run that reached its end: run_days (the day it was run to), steps, and
// completed = 1. Both programs write their file only once the run has
// reached run_days, so a file without completed = 1 is not a finished run.
void add_run_end(Attributes& attributes, double run_days, long steps);

} // namespace sphsw::format
