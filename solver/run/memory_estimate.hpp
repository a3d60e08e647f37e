// The memory a run needs, estimated before it starts, so that a particle
// count too large for the machine is a clear error at once rather than a
// bad_alloc (or the kernel's OOM killer) minutes into the particle set.
#pragma once

#include <cstddef>

namespace sphsw {

// Bytes one rank needs for N particles. Measured peak resident sets of
// `sphsw run --case W6 --days 0.1 --output-days 0.1`, one rank (Release,
// 1465a56): 143 MB at N = 10242, 283 MB at 40962, i.e. 4.55 kB per
// particle (2.55 kB on 9f8a04e: since 1465a56 the Verlet skin can be 1.0
// and the reference set's pair geometry is kept; W6 takes the largest
// skin). Every rank holds the whole particle set while it is built
// (simulation.hpp: replicated, then distributed), so each rank is charged
// for all N. The estimate takes 6 kB per particle (a margin of 30 % for
// other cases and kernels) plus, on the root rank, what the recorder keeps
// per output time: 9 numbers per particle and 5 fields on the 360 x 180
// grid.
double estimated_bytes_per_rank(std::size_t particles, std::size_t output_times);

// Throws std::invalid_argument naming --particles when 'ranks_here' ranks
// of N particles would need more than this machine's available memory.
void check_memory(std::size_t particles, std::size_t output_times, int ranks_here);

} // namespace sphsw
