// The memory a spectral run needs, estimated before the model allocates, so
// that a truncation too large for the machine is a clear error at once
// (exit 2) rather than a std::bad_alloc or the OOM killer later, as
// sphsw run's --particles estimate (solver/run/memory_estimate.hpp).
#pragma once

#include <cstddef>

namespace sphsw::spectral {

// Bytes for truncation T and 'outputs' output times. Measured peak resident
// sets of one step (Release, 280f58e, one thread): the semi-implicit
// leapfrog 106 MB at T341, 360 MB at T682, 1.38 GB at T1365 (730 bytes per
// T^2 above about 20 MB: the Gaussian grid's 4.5 T^2 points in a dozen
// grid fields, and T^2 / 2 coefficients in some thirty); the Lawson RK4
// with --coefficients 141 MB at T341 and 472 MB at T682 (949 bytes per
// T^2). The estimate takes 1000 bytes per T^2 plus 40 MB, and per output
// the five 1-degree fields (2.6 MB) and, with --coefficients, the four
// coefficient fields kept (32 T^2 bytes, taken as 40).
double estimated_model_bytes(int truncation, std::size_t outputs, bool coefficients);

// Throws std::invalid_argument naming --truncation when the estimate
// exceeds the memory this process can still have (available_memory.hpp).
void check_model_memory(int truncation, std::size_t outputs, bool coefficients);

} // namespace sphsw::spectral
