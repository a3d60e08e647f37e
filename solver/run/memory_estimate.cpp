#include "solver/run/memory_estimate.hpp"

#include "solver/file_contract/available_memory.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>

namespace sphsw {

double estimated_bytes_per_rank(std::size_t particles, std::size_t output_times) {
  const double n = static_cast<double>(particles);
  const double base = 40e6, per_particle = 6e3;
  const double per_output = 9 * 8 * n + 5 * 360.0 * 180.0 * 8;
  return base + per_particle * n + per_output * static_cast<double>(output_times);
}

void check_memory(std::size_t particles, std::size_t output_times, int ranks_here) {
  const double need = estimated_bytes_per_rank(particles, output_times) * ranks_here;
  const double have = format::available_memory_bytes();
  if (have <= 0 || need <= have) return; // unknown: let the run try
  char line[256];
  std::snprintf(line, sizeof line,
                "--particles %zu needs about %.1f GB of memory (%d rank(s) on this machine, each about 6 kB per "
                "particle), more than the %.1f GB available",
                particles, need / 1e9, ranks_here, have / 1e9);
  throw std::invalid_argument(line);
}

} // namespace sphsw
