#include "solver/file_contract/available_memory.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

namespace sphsw::format {

namespace {

// The value in kB of the line 'key' of a /proc file; 0 if absent.
double proc_kib(const char* file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) != 0) continue;
    std::istringstream s(line.substr(key.size()));
    double kib = 0;
    if (s >> kib) return kib;
  }
  return 0;
}

} // namespace

double available_memory_bytes() {
  const double machine = proc_kib("/proc/meminfo", "MemAvailable:") * 1024.0;
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return machine;
  // Allocations fail once the address space reaches the limit, whatever
  // the machine has free.
  const double room = std::max(0.0, static_cast<double>(limit.rlim_cur) - proc_kib("/proc/self/status", "VmSize:") * 1024.0);
  return machine > 0 ? std::min(machine, room) : room;
}

} // namespace sphsw::format
