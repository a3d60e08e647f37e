// `--run-digest HEX` of `sphsw run` and `sphsw-spectral run`: a digest the
// caller (validate campaign) made of everything that determines the run's
// result. The program does nothing with it but store it verbatim as the
// global attribute run_digest (Provenance reads it from the command line,
// provenance.cpp), so a run file says which inputs it is the result of
// (docs/user/file_contract.md, "run_digest"). Header-only: one line in each
// program's command line.
#pragma once

#include <CLI/CLI.hpp>

#include <cctype>
#include <string>

namespace sphsw::format {

inline void add_run_digest_option(CLI::App* command) {
  static std::string value; // read back from argv by Provenance
  command
      ->add_option("--run-digest", value,
                   "Store HEX (1-128 hexadecimal digits, e.g. a sha256 of the run's inputs) as the run file's "
                   "global attribute run_digest; nothing else changes")
      ->type_name("HEX")
      ->check(
          [](const std::string& s) {
            if (s.empty() || s.size() > 128) return std::string("a run digest is 1 to 128 hexadecimal digits");
            for (const char c : s)
              if (!std::isxdigit(static_cast<unsigned char>(c)))
                return std::string("a run digest is hexadecimal digits only");
            return std::string();
          },
          "HEX");
}

} // namespace sphsw::format
