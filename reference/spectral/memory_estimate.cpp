#include "reference/spectral/memory_estimate.hpp"

#include "solver/file_contract/available_memory.hpp"

#include <cstdio>
#include <stdexcept>

namespace sphsw::spectral {

double estimated_model_bytes(int truncation, std::size_t outputs, bool coefficients) {
  const double T2 = static_cast<double>(truncation) * truncation;
  const double per_output = 5 * 360.0 * 180.0 * 8 + (coefficients ? 40 * T2 : 0.0);
  return 40e6 + 1000 * T2 + per_output * static_cast<double>(outputs);
}

void check_model_memory(int truncation, std::size_t outputs, bool coefficients) {
  const double need = estimated_model_bytes(truncation, outputs, coefficients);
  const double have = format::available_memory_bytes();
  if (have <= 0 || need <= have) return; // unknown: let the run try
  char line[256];
  std::snprintf(line, sizeof line,
                "--truncation %d needs about %.2f GB of memory (about 1 kB per T^2), more than the %.2f GB "
                "available",
                truncation, need / 1e9, have / 1e9);
  throw std::invalid_argument(line);
}

} // namespace sphsw::spectral
