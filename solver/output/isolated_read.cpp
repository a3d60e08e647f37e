#include "solver/output/isolated_read.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <netcdf.h>

#include <cstring>
#include <vector>
#include <stdexcept>

namespace sphsw {

namespace {

double seconds_now() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// In the child: no core file of an abort (a user's disk is not filled by
// probes of a corrupt file), and nothing on the terminal (HDF5's own
// assertion text is not the program's message). Then the read, and _exit:
// no atexit handler of the parent's libraries (MPI) runs in the child.
[[noreturn]] void child(const std::function<void()>& read, pid_t parent) {
  // Killed with its parent (a corrupt file can send libhdf5 into an
  // endless loop: the child must not outlive a parent stopped by a user or
  // a time limit).
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(0); // the parent died before the line above
  const rlimit no_core{0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0) {
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
  }
  try {
    read();
  } catch (...) {
    // An error the reader reports itself: the parent's own read says it.
  }
  ::_exit(0);
}

// Every attribute and every variable's values of group g and its groups.
void read_group(int g) {
  int natts = 0, nvars = 0, ngroups = 0;
  if (nc_inq_natts(g, &natts) != NC_NOERR || nc_inq_varids(g, &nvars, nullptr) != NC_NOERR ||
      nc_inq_grps(g, &ngroups, nullptr) != NC_NOERR)
    return;
  std::vector<char> bytes;
  auto attributes = [&](int var, int count) {
    for (int k = 0; k < count; ++k) {
      char name[NC_MAX_NAME + 1];
      nc_type type;
      std::size_t len = 0, size = 0;
      if (nc_inq_attname(g, var, k, name) != NC_NOERR || nc_inq_att(g, var, name, &type, &len) != NC_NOERR ||
          type == NC_STRING || nc_inq_type(g, type, nullptr, &size) != NC_NOERR)
        continue;
      bytes.resize(len * size + 1);
      nc_get_att(g, var, name, bytes.data());
    }
  };
  attributes(NC_GLOBAL, natts);
  std::vector<int> vars(static_cast<std::size_t>(nvars));
  nc_inq_varids(g, &nvars, vars.data());
  for (int v : vars) {
    int ndims = 0, nvatts = 0;
    nc_type type;
    std::size_t size = 0, values = 1;
    if (nc_inq_var(g, v, nullptr, &type, &ndims, nullptr, &nvatts) != NC_NOERR || type == NC_STRING ||
        nc_inq_type(g, type, nullptr, &size) != NC_NOERR)
      continue;
    attributes(v, nvatts);
    std::vector<int> dims(static_cast<std::size_t>(ndims));
    nc_inq_vardimid(g, v, dims.data());
    for (int d : dims) {
      std::size_t len = 0;
      nc_inq_dimlen(g, d, &len);
      values *= len;
    }
    bytes.resize(values * size + 1);
    nc_get_var(g, v, bytes.data());
  }
  std::vector<int> groups(static_cast<std::size_t>(ngroups));
  nc_inq_grps(g, &ngroups, groups.data());
  for (int child_group : groups) read_group(child_group);
}

} // namespace

void read_every_value(const std::string& path) {
  int ncid = -1;
  if (nc_open(path.c_str(), NC_NOWRITE, &ncid) != NC_NOERR) return;
  read_group(ncid);
  nc_close(ncid);
}

void probe_read_in_child(const std::string& path, const std::function<void()>& read, double timeout_seconds) {
  // A large file takes longer to read: 10 MB/s on top of the base, far
  // slower than any disk and inflate, so a legitimate file never times out.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) timeout_seconds += static_cast<double>(st.st_size) / 1e7;
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) return; // no child to spare: read as without the probe
  if (pid == 0) child(read, parent);
  const double deadline = seconds_now() + timeout_seconds;
  int status = 0;
  long pause_ns = 100000; // 0.1 ms, doubling to 20 ms: a small file's probe costs a millisecond
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) return; // the child is not ours to wait for (SIGCHLD ignored)
    if (seconds_now() > deadline) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
      throw std::runtime_error("cannot read '" + path + "': reading it did not end within " +
                               std::to_string(static_cast<long>(timeout_seconds)) +
                               " s (the file is corrupt, or the file system does not answer)");
    }
    const timespec pause{0, pause_ns};
    ::nanosleep(&pause, nullptr);
    pause_ns = pause_ns * 2 > 20000000 ? 20000000 : pause_ns * 2;
  }
  if (WIFSIGNALED(status))
    throw std::runtime_error("cannot read '" + path + "': the file is corrupt (the HDF5 library aborted reading it, "
                             "signal " + std::to_string(WTERMSIG(status)) + ")");
}

void probe_read_on_root(const std::string& path, const std::function<void()>& read, MPI_Comm comm,
                        double timeout_seconds) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  std::string problem;
  if (rank == 0) {
    try {
      probe_read_in_child(path, read, timeout_seconds);
    } catch (const std::exception& e) {
      problem = e.what();
    }
  }
  int length = static_cast<int>(problem.size());
  MPI_Bcast(&length, 1, MPI_INT, 0, comm);
  problem.resize(static_cast<std::size_t>(length));
  MPI_Bcast(problem.data(), length, MPI_CHAR, 0, comm);
  if (!problem.empty()) throw std::runtime_error(problem);
}

} // namespace sphsw
