#include "solver/base/instruction_set.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace sphsw {

const char* name(InstructionSet set) {
  switch (set) {
  case InstructionSet::baseline: return "baseline";
  case InstructionSet::avx2: return "avx2";
  case InstructionSet::avx512: return "avx512";
  }
  return "?";
}

std::vector<InstructionSet> available_instruction_sets() {
  std::vector<InstructionSet> sets = {InstructionSet::baseline};
#if defined(__x86_64__) && defined(__GNUC__)
  // libgcc's detection checks the CPU's feature bits and that the
  // operating system saves the wider registers (XCR0).
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2")) sets.push_back(InstructionSet::avx2);
  if (__builtin_cpu_supports("avx512f")) sets.push_back(InstructionSet::avx512);
#endif
  return sets;
}

namespace {
InstructionSet choose() {
  const auto sets = available_instruction_sets();
  const char* wanted = std::getenv("SPHSW_INSTRUCTION_SET");
  if (wanted == nullptr || *wanted == '\0') return sets.back();
  std::string names;
  for (InstructionSet s : sets) {
    if (std::string(wanted) == name(s)) return s;
    names += std::string(names.empty() ? "" : ", ") + name(s);
  }
  throw std::runtime_error("SPHSW_INSTRUCTION_SET=" + std::string(wanted) +
                           ": not an instruction set this machine runs (it has: " + names + ")");
}
} // namespace

InstructionSet instruction_set_in_use() {
  static const InstructionSet set = choose();
  return set;
}

} // namespace sphsw
