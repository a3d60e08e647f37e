#include "solver/file_contract/provenance.hpp"

#include "solver/file_contract/shell_quote.hpp"

#include "build_info.hpp" // generated at build time by solver/file_contract/build_info.cmake

#include <mpi.h>
#include <netcdf.h>

#include <ctime>
#include <filesystem>
#include <unistd.h>
#include <vector>

namespace sphsw::format {

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

std::string git_commit() { return build_info::git_commit; }
bool git_dirty() { return build_info::git_dirty; }
std::string build_description() {
  return std::string(build_info::compiler) + "; " + build_info::build_type + "; " + build_info::flags;
}

std::string portable_path(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  if (!p.is_absolute()) return path;
  const fs::path normal = p.lexically_normal();
  const fs::path root = fs::path(build_info::source_dir).lexically_normal();
  const fs::path inside = normal.lexically_relative(root);
  if (!root.empty() && !inside.empty() && *inside.begin() != "..") return inside.generic_string();
  return normal.filename().string();
}

std::string portable_argument(const std::string& arg) {
  // --out=/abs/run.nc as well as /abs/run.nc
  if (arg.rfind("--", 0) == 0) {
    if (const auto eq = arg.find('='); eq != std::string::npos)
      return arg.substr(0, eq + 1) + portable_path(arg.substr(eq + 1));
    return arg;
  }
  return portable_path(arg);
}

std::string version_text(const std::string& program) {
  const std::string commit = git_commit() == "unknown" ? "unknown" : git_commit().substr(0, 12);
  return program + " " + build_info::version + " (commit " + commit + (git_dirty() ? "-dirty" : "") + ", " +
         build_info::build_type + " build)";
}

Provenance::Provenance(int argc, const char* const* argv, int ranks)
    : start_(std::chrono::steady_clock::now()), start_utc_(utc_now()), ranks_(ranks) {
  // Quoted for a POSIX shell (shell_quote.hpp): pasted, the line runs the
  // same command with the same words.
  std::vector<std::string> words;
  for (int i = 0; i < argc; ++i) {
    words.push_back(portable_argument(argv[i]));
    // --run-digest HEX (run_digest_option.hpp): stored verbatim as run_digest
    const std::string arg = argv[i];
    if (arg == "--run-digest" && i + 1 < argc) run_digest_ = argv[i + 1];
    else if (arg.rfind("--run-digest=", 0) == 0) run_digest_ = arg.substr(13);
  }
  command_line_ = shell_join(words);
}

double Provenance::wall_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Provenance::add_to(Attributes& a) const {
  char host[256] = "unknown";
  ::gethostname(host, sizeof host - 1);
  char mpi_version[MPI_MAX_LIBRARY_VERSION_STRING] = "";
  int len = 0;
  MPI_Get_library_version(mpi_version, &len);
  std::string mpi(mpi_version, static_cast<std::size_t>(len));
  if (const auto cut = mpi.find_first_of(",\n"); cut != std::string::npos) mpi.resize(cut);

  a.text["git_commit"] = git_commit();
  a.numbers["git_dirty"] = git_dirty() ? 1 : 0;
  a.text["compiler"] = build_info::compiler;
  a.text["build_type"] = build_info::build_type;
  a.text["compiler_flags"] = build_info::flags;
  a.text["mpi_library"] = mpi;
  a.text["netcdf_library"] = nc_inq_libvers();
  a.numbers["ranks"] = ranks_;
  a.text["host"] = host;
  a.text["start_utc"] = start_utc_;
  a.text["end_utc"] = utc_now();
  a.numbers["wall_seconds"] = wall_seconds();
  a.numbers["core_seconds"] = wall_seconds() * ranks_;
  a.text["command_line"] = command_line_;
  if (!run_digest_.empty()) a.text["run_digest"] = run_digest_;
  // CF's audit trail, which nco and cdo append their own commands to.
  a.text["history"] = a.text["end_utc"] + " " + command_line_;
}

} // namespace sphsw::format
