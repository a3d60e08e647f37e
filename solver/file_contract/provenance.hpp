// Provenance attributes that every field file carries (docs/user/file_contract.md):
// commit and dirty flag, compiler and flags, library versions, ranks, host,
// UTC start and end, wall seconds, command line and CF history.
//
// No absolute path of the machine is written into a file: a path under the
// source tree the program was compiled from is recorded relative to it
// (reference/data/W5_T213.nc, build/solver/sphsw), any other absolute path
// by its file name alone.
#pragma once

#include "solver/file_contract/field_file.hpp"

#include <chrono>
#include <string>

namespace sphsw::format {

class Provenance {
public:
  // Records the start time and the command line.
  Provenance(int argc, const char* const* argv, int ranks);

  // Seconds since construction.
  double wall_seconds() const;

  // All provenance attributes, with the end time and wall seconds as of now.
  void add_to(Attributes& attributes) const;

  const std::string& command_line() const { return command_line_; }
  // --run-digest HEX as given (run_digest_option.hpp), "" without it.
  const std::string& run_digest() const { return run_digest_; }

private:
  std::chrono::steady_clock::time_point start_;
  std::string start_utc_;
  std::string command_line_;
  std::string run_digest_;
  int ranks_;
};

std::string utc_now();
std::string portable_path(const std::string& path);
// A command-line word: a path (also the value of --option=path) made portable.
std::string portable_argument(const std::string& arg);
std::string git_commit();      // filled in at build time
bool git_dirty();
std::string build_description(); // compiler, build type and flags
// What --version prints: "sphsw 0.1 (commit 653d6e1c1517-dirty, Release build)".
std::string version_text(const std::string& program);

} // namespace sphsw::format
