// Lanes: eight doubles, one per particle of a batch, operated on element by
// element (GCC's vector extension). Code written on Lanes reads like the
// scalar formula and does the scalar formula's arithmetic in every lane:
// no lane ever reads another, so a particle's result does not depend on the
// batch it falls in, nor on the instruction set that runs it (the compiler
// lowers one Lanes operation to four SSE2, two AVX2 or one AVX-512
// instruction; instruction_set.hpp).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

// Lanes never cross a call (everything on them is inlined), so GCC's note
// that a 64-byte vector argument's ABI depends on AVX-512 does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace sphsw {

inline constexpr int lane_count = 8;
// Aligned to their size whatever the instruction set: by default GCC aligns
// a vector type to the widest vector the *baseline* supports (16 bytes),
// while the AVX-512 code assumes 64.
using Lanes = double __attribute__((vector_size(lane_count * sizeof(double)), aligned(64)));
using LaneMask = std::int64_t __attribute__((vector_size(lane_count * sizeof(std::int64_t)), aligned(64)));

// A growable array of Lanes. Not std::vector<Lanes>: attributes on a
// template argument are dropped (the elements would be 16-byte aligned);
// those of a struct are part of its type.
class LaneArray {
public:
  void resize(std::size_t n) { storage_.resize(n); }
  Lanes& operator[](std::size_t k) { return storage_[k].value; }
  const Lanes& operator[](std::size_t k) const { return storage_[k].value; }
  const Lanes* data() const { return &storage_.data()->value; }

private:
  struct alignas(64) Element {
    Lanes value;
  };
  std::vector<Element> storage_;
};

// Inlined into each instruction-set variant of its caller (a call would run
// the baseline code and pass Lanes through memory).
#define SPHSW_LANES_INLINE [[gnu::always_inline]] inline

SPHSW_LANES_INLINE Lanes broadcast(double v) { return Lanes{v, v, v, v, v, v, v, v}; }

// Elements first .. first + lanes - 1 of an array as Lanes (lanes <= 8, less
// only for the last batch of a loop over particles); the lanes past them
// hold 'pad'. A whole batch is one vector load or store: GCC turns the lane
// loop, whose count it cannot see, into a rep movs (tens of cycles to
// start, each time), which was a third of the kick's time.
SPHSW_LANES_INLINE Lanes load_lanes(const double* a, std::size_t first, int lanes, double pad) {
  Lanes r;
  if (lanes == lane_count) {
    std::memcpy(&r, a + first, sizeof r);
    return r;
  }
  r = broadcast(pad);
  for (int l = 0; l < lanes; ++l) r[l] = a[first + static_cast<std::size_t>(l)];
  return r;
}

SPHSW_LANES_INLINE void store_lanes(double* a, std::size_t first, int lanes, Lanes v) {
  if (lanes == lane_count) {
    std::memcpy(a + first, &v, sizeof v);
    return;
  }
  for (int l = 0; l < lanes; ++l) a[first + static_cast<std::size_t>(l)] = v[l];
}

SPHSW_LANES_INLINE Lanes lane_sqrt(Lanes v) {
  Lanes r;
  for (int l = 0; l < lane_count; ++l) r[l] = std::sqrt(v[l]);
  return r;
}

SPHSW_LANES_INLINE Lanes lane_min(Lanes a, Lanes b) { return b < a ? b : a; }
SPHSW_LANES_INLINE Lanes lane_max(Lanes a, Lanes b) { return a < b ? b : a; }

} // namespace sphsw
