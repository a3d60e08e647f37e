#include "solver/particles/particle_arrays.hpp"

namespace sphsw {

namespace {
template <class T> void apply(std::vector<T>& a, const std::vector<std::size_t>& order) {
  std::vector<T> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}
} // namespace

void Particles::permute(const std::vector<std::size_t>& order) {
  apply(id, order);
  for (auto* a : {&x, &y, &z, &u, &v, &w, &m, &h}) apply(*a, order);
}

} // namespace sphsw
