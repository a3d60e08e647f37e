#include "reference/spectral/stability_check.hpp"

#include <cmath>
#include <cstdio>

namespace sphsw::spectral {

std::string ModelInstability::text() const {
  char line[512];
  std::snprintf(line, sizeof line, "step %ld, day %.6g: %s = %.6g (%s)", step, day, quantity.c_str(), value,
                rule.c_str());
  return line;
}

std::optional<ModelInstability> find_instability(const ModelState& state, const Truncation& truncation) {
  const std::pair<const char*, const Coefficients*> fields[] = {
      {"vorticity", &state.vorticity}, {"divergence", &state.divergence}, {"geopotential", &state.geopotential}};
  for (const auto& [name, c] : fields) {
    for (int m = 0; m <= truncation.T(); ++m)
      for (int l = m; l <= truncation.T(); ++l) {
        const Complex z = (*c)[truncation.index(l, m)];
        if (std::isfinite(z.real()) && std::isfinite(z.imag())) continue;
        ModelInstability x;
        x.quantity = std::string(name) + " coefficient (l " + std::to_string(l) + ", m " + std::to_string(m) + ")";
        x.value = std::isfinite(z.real()) ? z.imag() : z.real();
        x.rule = "must be finite";
        return x;
      }
  }
  return std::nullopt;
}

std::optional<ModelInstability> find_instability_on_grid(const ShallowWaterDynamics& dynamics,
                                                         const ModelState& state) {
  GridValues phi;
  dynamics.transform().synthesise(state.geopotential, phi);
  const RingGrid& g = dynamics.transform().grid();
  for (std::size_t k = 0; k < phi.size(); ++k) {
    if (phi[k] > 0) continue; // also false for NaN
    char where[96];
    constexpr double degrees = 180 / 3.14159265358979323846;
    std::snprintf(where, sizeof where, "depth h on the model grid at lat %.4g, lon %.4g", g.latitude[k / g.nlon] * degrees,
                  g.longitude(k % g.nlon) * degrees);
    return ModelInstability{0, 0, where, phi[k] / earth::gravity, "must be > 0"};
  }
  return std::nullopt;
}

std::optional<ModelInstability> find_instability(const SynthesisedFields& f, const format::LatLonGrid& grid) {
  auto at = [&grid](const char* what, std::size_t k) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s at lat %g, lon %g", what, grid.lat_deg[k / grid.nlon()],
                  grid.lon_deg[k % grid.nlon()]);
    return std::string(buf);
  };
  const std::pair<const char*, const std::vector<double>*> fields[] = {
      {"depth h", &f.depth}, {"wind u", &f.east}, {"wind v", &f.north}, {"vorticity zeta", &f.vorticity}};
  for (const auto& [name, values] : fields)
    for (std::size_t k = 0; k < values->size(); ++k)
      if (!std::isfinite((*values)[k])) return ModelInstability{0, 0, at(name, k), (*values)[k], "must be finite"};
  for (std::size_t k = 0; k < f.depth.size(); ++k)
    if (!(f.depth[k] > 0)) return ModelInstability{0, 0, at("depth h", k), f.depth[k], "must be > 0"};
  return std::nullopt;
}

} // namespace sphsw::spectral
