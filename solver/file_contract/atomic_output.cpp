#include "solver/file_contract/atomic_output.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <cstdio>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <fcntl.h>
#include <unistd.h>

namespace sphsw::format {

namespace {

// The signal handler may only call async-signal-safe functions (unlink,
// raise, sigaction): the paths live in fixed buffers, a slot is in use while
// its flag is set.
constexpr int slots = 4;
constexpr std::size_t max_path = 4096;
char registered_path[slots][max_path];
volatile std::sig_atomic_t registered[slots] = {0, 0, 0, 0};

extern "C" void remove_partials_and_die(int sig) {
  for (int k = 0; k < slots; ++k)
    if (registered[k]) ::unlink(registered_path[k]);
  // End by the signal itself, so the parent sees how this process ended.
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
}

void install_handlers() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  for (int sig : {SIGTERM, SIGINT}) {
    struct sigaction old {};
    ::sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue; // e.g. started with nohup: keep ignoring
    struct sigaction act {};
    act.sa_handler = remove_partials_and_die;
    sigemptyset(&act.sa_mask);
    ::sigaction(sig, &act, nullptr);
  }
}

std::runtime_error system_error(const std::string&, const std::string& what, int err) {
  return std::runtime_error(what + ": " + std::strerror(err));
}

} // namespace

std::string partial_name(const std::string& path) { return path + ".partial." + std::to_string(::getpid()); }

int remove_stale_partials(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string prefix = p.filename().string() + ".partial.";
  std::error_code ec;
  int removed = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
    const long pid = std::stol(digits);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue; // alive (or not ours to judge)
    std::error_code rm;
    if (fs::is_regular_file(it->path(), rm) && fs::remove(it->path(), rm)) ++removed;
  }
  return removed;
}

void check_writable(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (path.empty() || p.filename().empty() || p.filename() == "." || p.filename() == "..")
    throw std::runtime_error("output path '" + path + "' names no file");
  if (!fs::is_directory(dir, ec))
    throw std::runtime_error("output directory '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw std::runtime_error("output directory '" + dir.string() + "' is not writable");
  const fs::file_status st = fs::status(p, ec); // follows a symbolic link to what it names
  if (fs::is_directory(st)) throw std::runtime_error("output path '" + path + "' is a directory");
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    const char* kind = fs::is_fifo(st)             ? "a FIFO"
                       : fs::is_character_file(st) ? "a character device"
                       : fs::is_block_file(st)     ? "a block device"
                       : fs::is_socket(st)         ? "a socket"
                                                   : "not a regular file";
    throw std::runtime_error("output path '" + path + "' exists and is " + kind +
                             "; refusing to replace it (give a regular file's path)");
  }
}

void check_free_space(const std::string& path, std::size_t bytes) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  struct statvfs v {};
  if (::statvfs(dir.c_str(), &v) != 0) return; // unknown: let the write try
  const double free_bytes = static_cast<double>(v.f_bavail) * static_cast<double>(v.f_frsize);
  if (free_bytes >= static_cast<double>(bytes)) return;
  char line[256];
  std::snprintf(line, sizeof line, "the file needs about %.3g MB and '%s' has %.3g MB free (no space left on device)",
                static_cast<double>(bytes) / 1e6, dir.c_str(), free_bytes / 1e6);
  throw std::runtime_error(line);
}

void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw system_error(path, "opening " + path + " to sync it", errno);
  const int status = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (status != 0) throw system_error(path, "syncing " + path, err);
}

PartialFileGuard::PartialFileGuard(const std::string& partial) {
  install_handlers();
  if (partial.size() >= max_path) return; // too long to register; the catch blocks still remove it
  for (int k = 0; k < slots; ++k)
    if (!registered[k]) {
      std::memcpy(registered_path[k], partial.c_str(), partial.size() + 1);
      registered[k] = 1;
      slot_ = k;
      return;
    }
}

PartialFileGuard::~PartialFileGuard() {
  if (slot_ >= 0) registered[slot_] = 0;
}

} // namespace sphsw::format
