#include "solver/reproducible_sum.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace sphsw {

namespace {

constexpr int fraction_bits = 96;
__extension__ typedef __int128 int128; // GCC and Clang; -Wpedantic knows it is an extension

// Adds 128-bit integers stored as two 64-bit words (the MPI user operation).
void add_int128(void* in, void* inout, int* len, MPI_Datatype*) {
  auto* a = static_cast<const unsigned char*>(in);
  auto* b = static_cast<unsigned char*>(inout);
  for (int i = 0; i < *len; ++i) {
    int128 x, y;
    std::memcpy(&x, a + 16 * i, 16);
    std::memcpy(&y, b + 16 * i, 16);
    y += x;
    std::memcpy(b + 16 * i, &y, 16);
  }
}

} // namespace

std::vector<double> reproducible_sums(const std::vector<std::vector<double>>& terms, MPI_Comm comm) {
  const int q = static_cast<int>(terms.size());
  std::vector<double> largest(q, 0.0);
  std::vector<long long> counts(q + 1, 0); // non-finite terms per quantity, then the term count
  for (int k = 0; k < q; ++k) {
    for (double t : terms[k]) {
      if (!std::isfinite(t)) ++counts[k];
      else largest[k] = std::max(largest[k], std::abs(t));
    }
    counts[q] = std::max<long long>(counts[q], static_cast<long long>(terms[k].size()));
  }
  std::vector<long long> counts_all(q + 1);
  MPI_Allreduce(MPI_IN_PLACE, largest.data(), q, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(counts.data(), counts_all.data(), q + 1, MPI_LONG_LONG, MPI_SUM, comm);
  if (counts_all[q] >= (1LL << 31))
    throw std::runtime_error("reproducible_sums: more than 2^31 terms would overflow the 128-bit sum");

  std::vector<int> exponent(q, 0);
  std::vector<int128> sums(q, 0);
  for (int k = 0; k < q; ++k) {
    if (largest[k] == 0 || counts_all[k] > 0) continue;
    std::frexp(largest[k], &exponent[k]); // largest < 2^exponent
    const int shift = fraction_bits - exponent[k];
    for (double t : terms[k]) sums[k] += static_cast<int128>(std::ldexp(t, shift)); // exact scaling, truncation
  }
  MPI_Datatype int128_type;
  MPI_Type_contiguous(16, MPI_BYTE, &int128_type);
  MPI_Type_commit(&int128_type);
  MPI_Op op;
  MPI_Op_create(&add_int128, 1, &op);
  std::vector<int128> total(q, 0);
  MPI_Allreduce(sums.data(), total.data(), q, int128_type, op, comm);
  MPI_Op_free(&op);
  MPI_Type_free(&int128_type);

  std::vector<double> out(q, 0.0);
  for (int k = 0; k < q; ++k) {
    if (counts_all[k] > 0) out[k] = std::numeric_limits<double>::quiet_NaN();
    else if (largest[k] > 0) out[k] = std::ldexp(static_cast<double>(total[k]), exponent[k] - fraction_bits);
  }
  return out;
}

} // namespace sphsw
