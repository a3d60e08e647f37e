// Global sums whose value does not depend on the order of the terms, nor on
// how the terms are spread over ranks: the diagnostics of a run must be
// bitwise the same at any rank count.
//
// Each term t of quantity k is rounded (towards zero) to an integer multiple
// of 2^(E_k - 96), where 2^E_k bounds every |t| of k over all ranks (a global
// maximum, which is exact), and the integers are added exactly in 128 bits:
// integer addition is associative, so any reduction tree gives the same
// bits. 96 fraction bits leave 31 bits of headroom (up to 2^31 terms), and
// the rounding error per term is 2^-96 of the largest term, far below the
// 2^-53 of one double addition. A non-finite term makes the sum NaN.
#pragma once

#include <mpi.h>

#include <vector>

namespace sphsw {

// terms[k]: this rank's terms of quantity k. Collective over comm; returns
// the global sum of each quantity on every rank.
std::vector<double> reproducible_sums(const std::vector<std::vector<double>>& terms, MPI_Comm comm);

} // namespace sphsw
