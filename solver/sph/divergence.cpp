#include "solver/sph/divergence.hpp"

namespace sphsw {

void surface_divergence(const Particles& p, const PairGeometry& g, std::vector<double>& divergence) {
  divergence.resize(p.owned);
  surface_divergence_over(p, g, 0, p.owned, divergence.data());
}

} // namespace sphsw
