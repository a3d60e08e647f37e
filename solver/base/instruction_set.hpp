// The vector instruction set that the pair passes run on.
//
// The build targets the x86-64 baseline (SSE2, 2 doubles per instruction)
// so that one binary runs on any x86-64 machine. The passes that cost the
// most (the least-squares weights, the depth pass's kernel) are compiled a
// second and a third time for AVX2 and AVX-512 and chosen at run time.
// Their arithmetic is element by element on fixed lanes (simd_lanes.hpp)
// and never fused (-ffp-contract=off), so every path gives the same results
// to the bit: only the speed depends on the machine (tests check it).
#pragma once

#include <vector>

namespace sphsw {

enum class InstructionSet { baseline, avx2, avx512 };

// "baseline", "avx2" or "avx512".
const char* name(InstructionSet set);

// The sets this machine (CPU and operating system) can run, baseline first.
std::vector<InstructionSet> available_instruction_sets();

// What the passes use: the widest available set, or the one named by the
// environment variable SPHSW_INSTRUCTION_SET (for benchmarks and checks);
// an unknown or unavailable name throws std::runtime_error. Read once.
InstructionSet instruction_set_in_use();

// Runs f() compiled for 'set': every call in f that the compiler can see is
// inlined into the variant (gnu::flatten), so the whole pass is generated
// for that instruction set. Each caller's f gets its own three variants.
template <class F> void with_instruction_set(InstructionSet set, F&& f);

#if defined(__x86_64__) && defined(__GNUC__)
namespace instruction_set_variants {
template <class F> [[gnu::flatten]] void baseline(F& f) { f(); }
template <class F> [[gnu::target("avx2"), gnu::flatten]] void avx2(F& f) { f(); }
template <class F> [[gnu::target("avx512f"), gnu::flatten]] void avx512(F& f) { f(); }
} // namespace instruction_set_variants

template <class F> void with_instruction_set(InstructionSet set, F&& f) {
  switch (set) {
  case InstructionSet::avx512: return instruction_set_variants::avx512(f);
  case InstructionSet::avx2: return instruction_set_variants::avx2(f);
  case InstructionSet::baseline: break;
  }
  instruction_set_variants::baseline(f);
}
#else
template <class F> void with_instruction_set(InstructionSet, F&& f) { f(); }
#endif

} // namespace sphsw
