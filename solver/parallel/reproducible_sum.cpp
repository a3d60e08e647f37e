#include "solver/parallel/reproducible_sum.hpp"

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

// static_cast<int128>(x) for |x| < 2^96, without the library's software
// conversion (__fixunsdfti, a tenth of the set-up's time at N = 163842 when
// the mass fit's conjugate gradients summed through it): below 2^63 the
// hardware truncation; above it x is an integer (its ulp is at least 2^11),
// split exactly into x = hi 2^40 + lo (hi has at most 53 significant bits,
// and x - hi 2^40 is representable, so the subtraction is exact). The same
// integer, bit for bit.
inline int128 truncate_to_int128(double x) {
  if (std::abs(x) < 0x1p63) return static_cast<std::int64_t>(x);
  const double hi = std::trunc(x * 0x1p-40);
  return static_cast<int128>(static_cast<std::int64_t>(hi)) * (int128{1} << 40) +
         static_cast<std::int64_t>(x - hi * 0x1p40);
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
    // Exact scaling (a product by 2^shift is the correctly rounded t 2^shift,
    // as ldexp's is, while the factor is a normal double), then truncation.
    if (shift > -1000 && shift < 1000) {
      const double scale = std::ldexp(1.0, shift);
      for (double t : terms[k]) sums[k] += truncate_to_int128(t * scale);
    } else {
      for (double t : terms[k]) sums[k] += truncate_to_int128(std::ldexp(t, shift));
    }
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
