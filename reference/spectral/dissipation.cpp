#include "reference/spectral/dissipation.hpp"

#include <array>
#include <cmath>
#include <utility>

namespace sphsw::spectral {

double Dissipation::stswm_hyperdiffusion(int T) {
  static constexpr std::array<std::pair<double, double>, 3> table{{{42, 5e15}, {85, 3.1e14}, {213, 8e12}}};
  const double t = T;
  // Segment containing T; the end segments extrapolate.
  std::size_t k = 0;
  while (k + 2 < table.size() && t > table[k + 1].first) ++k;
  const auto [t0, n0] = table[k];
  const auto [t1, n1] = table[k + 1];
  const double slope = std::log(n1 / n0) / std::log(t1 / t0);
  return n0 * std::exp(slope * std::log(t / t0));
}

void Dissipation::apply(Coefficients& field, const Truncation& truncation, double dt, double radius) const {
  if (!active()) return;
  for (std::size_t i = 0; i < field.size(); ++i) {
    const double k2 = truncation.laplacian_eigenvalue(i) / (radius * radius);
    field[i] /= 1.0 + dt * coefficient * std::pow(k2, order);
  }
}

// Built with += (GCC 12 warns falsely, -Wrestrict, on "literal" + string).
std::string Dissipation::operator_name() const {
  if (!active()) return "none";
  if (order == 1) return "del2 diffusion";
  std::string name = "del";
  name += std::to_string(2 * order);
  name += " hyperdiffusion";
  return name;
}

std::string Dissipation::coefficient_units() const {
  std::string units = "m";
  units += std::to_string(2 * order);
  units += " s-1";
  return units;
}

} // namespace sphsw::spectral
