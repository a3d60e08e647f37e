#include "solver/sph/pair_geometry.hpp"

#include "solver/sph/pair_pass.hpp"

namespace sphsw {

using pair_pass_parts::PairTerms;
using pair_pass_parts::pair_pass_over;
using pair_pass_parts::start_pair_pass;

namespace {

template <bool Full>
void pair_pass(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius,
               PairGeometry& g, std::vector<double>* depth, InstructionSet set) {
  start_pair_pass<Full>(p, list, g, depth);
  with_instruction_set(set, [&] { pair_pass_over<Full>(p, list, kernel, radius, g, depth, 0, p.owned); });
}

} // namespace

void summation_depth(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                     double radius, PairGeometry& g, std::vector<double>& depth) {
  summation_depth(p, list, kernel, radius, g, depth, instruction_set_in_use());
}

void summation_depth(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                     double radius, PairGeometry& g, std::vector<double>& depth, InstructionSet set) {
  pair_pass<true>(p, list, kernel, radius, g, &depth, set);
}

void pair_weights(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius,
                  PairGeometry& g, InstructionSet set) {
  pair_pass<false>(p, list, kernel, radius, g, nullptr, set);
}

void pair_weights(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius,
                  PairGeometry& g) {
  pair_weights(p, list, kernel, radius, g, instruction_set_in_use());
}

void complete_pair_geometry(const Particles& p, const SphericalKernel& kernel, double radius, PairGeometry& g) {
  if (g.complete()) return;
  g.cos_angle.resize(g.pairs());
  g.dw_over_sin.resize(g.pairs());
  const double inv_a = 1.0 / radius;
  std::vector<double> chord2, w;
  PairTerms<true> terms;
  // On the instruction set in use, as the depth pass (its loops are element
  // by element: the same bits): a diagnostic step completes every pair.
  with_instruction_set(instruction_set_in_use(), [&] {
    for (std::size_t i = 0; i < p.owned; ++i) {
      const double xi = p.x[i] * inv_a, yi = p.y[i] * inv_a, zi = p.z[i] * inv_a;
      const std::size_t begin = g.start[i], n = g.start[i + 1] - begin;
      chord2.resize(n);
      w.resize(n);
      double farthest2 = 0;
      for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t j = g.index[begin + k];
        const double dx = xi - p.x[j] * inv_a, dy = yi - p.y[j] * inv_a, dz = zi - p.z[j] * inv_a;
        chord2[k] = dx * dx + dy * dy + dz * dz;
        farthest2 = std::max(farthest2, chord2[k]);
      }
      terms.compute(chord2.data(), n, farthest2, radius, kernel, w.data(), &g.cos_angle[begin], &g.dw_over_sin[begin]);
    }
  });
}

} // namespace sphsw
