// Temporary outputs (solver/file_contract/atomic_output.hpp): SIGTERM and SIGINT
// remove a registered partial file and still end the process by the signal;
// stale partials of dead processes are removed, those of live ones kept;
// existing non-regular files are refused as outputs.
#include "solver/file_contract/atomic_output.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace sphsw::format;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sphsw_atomic_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

void touch(const fs::path& p) { std::ofstream(p) << "partial"; }

// A child that registers (or not) 'file' and waits; the parent signals it.
// Returns the signal that ended the child (0 if it exited).
int kill_child_holding(const fs::path& file, bool guarded, int sig) {
  int ready[2];
  if (::pipe(ready) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(ready[0]);
    touch(file);
    if (guarded) {
      static PartialFileGuard* guard = new PartialFileGuard(file.string()); // lives until the signal
      (void)guard;
    }
    const char c = 1;
    if (::write(ready[1], &c, 1) != 1) ::_exit(3);
    for (;;) ::pause();
  }
  ::close(ready[1]);
  char c;
  const bool started = ::read(ready[0], &c, 1) == 1;
  ::close(ready[0]);
  if (!started) return -1;
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status) ? WTERMSIG(status) : 0;
}

} // namespace

TEST(AtomicOutput, SigtermRemovesARegisteredPartial) {
  const fs::path f = scratch("a.nc.partial.1");
  EXPECT_EQ(kill_child_holding(f, true, SIGTERM), SIGTERM); // still ends by the signal
  EXPECT_FALSE(fs::exists(f));
}

TEST(AtomicOutput, SigintRemovesARegisteredPartial) {
  const fs::path f = scratch("b.nc.partial.1");
  EXPECT_EQ(kill_child_holding(f, true, SIGINT), SIGINT);
  EXPECT_FALSE(fs::exists(f));
}

TEST(AtomicOutput, AnUnregisteredFileStays) {
  // The control: without the guard the signal leaves the file.
  const fs::path f = scratch("c.nc.partial.1");
  EXPECT_EQ(kill_child_holding(f, false, SIGTERM), SIGTERM);
  EXPECT_TRUE(fs::exists(f));
  fs::remove(f);
}

TEST(AtomicOutput, StalePartialsOfDeadProcessesAreRemoved) {
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0); // reaped: no process has this id now
  const fs::path out = scratch("run.nc");
  const fs::path stale = out.string() + ".partial." + std::to_string(dead);
  const fs::path live = out.string() + ".partial.1"; // init runs
  const fs::path other = scratch("other.nc.partial." + std::to_string(dead)); // not this output's
  for (const auto& p : {stale, live, other}) touch(p);
  EXPECT_EQ(remove_stale_partials(out.string()), 1);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  fs::remove(live);
  fs::remove(other);
}

TEST(AtomicOutput, NonRegularOutputsAreRefused) {
  const fs::path fifo = scratch("p.nc");
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THROW(check_writable(fifo.string()), std::runtime_error);
  const fs::path link = scratch("null.nc");
  fs::remove(link);
  fs::create_symlink("/dev/null", link);
  EXPECT_THROW(check_writable(link.string()), std::runtime_error); // a symbolic link to a device
  EXPECT_THROW(check_writable(scratch("").string() + "/"), std::runtime_error);
  const fs::path regular = scratch("ok.nc");
  touch(regular);
  EXPECT_NO_THROW(check_writable(regular.string()));
  EXPECT_NO_THROW(check_writable(scratch("new.nc").string()));
  fs::remove_all(fifo.parent_path());
}
