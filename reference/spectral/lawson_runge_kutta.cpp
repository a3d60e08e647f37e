#include "reference/spectral/lawson_runge_kutta.hpp"

#include <cmath>

namespace sphsw::spectral {

LawsonRungeKutta::LawsonRungeKutta(ShallowWaterDynamics& dynamics, double dt, Dissipation dissipation)
    : dynamics_(dynamics), dt_(dt), dissipation_(dissipation) {}

void LawsonRungeKutta::start(const ModelState& initial) {
  const Truncation& t = dynamics_.transform().truncation();
  u_ = initial;
  stage_ = k1_ = k2_ = k3_ = k4_ = ModelState::zeros(t);
  steps_ = 0;
}

void LawsonRungeKutta::damp(ModelState& x, double s, bool shifted) const {
  if (!dissipation_.active()) return;
  const Truncation& t = dynamics_.transform().truncation();
  const double a = dynamics_.transform().radius();
  const Coefficients& Ps = dynamics_.surface_geopotential();
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double k2 = t.laplacian_eigenvalue(i) / (a * a);
    const double e = std::exp(-s * dissipation_.coefficient * std::pow(k2, dissipation_.order));
    x.vorticity[i] *= e;
    x.divergence[i] *= e;
    x.geopotential[i] = shifted ? (x.geopotential[i] + Ps[i]) * e - Ps[i] : x.geopotential[i] * e;
  }
}

void LawsonRungeKutta::step() {
  const double h = dt_;
  const std::size_t n = u_.vorticity.size();
  // stage_ = u + c k, field by field.
  auto combine = [n](ModelState& out, const ModelState& x, double c, const ModelState& k) {
    for (std::size_t i = 0; i < n; ++i) {
      out.vorticity[i] = x.vorticity[i] + c * k.vorticity[i];
      out.divergence[i] = x.divergence[i] + c * k.divergence[i];
      out.geopotential[i] = x.geopotential[i] + c * k.geopotential[i];
    }
  };

  dynamics_.tendency(u_, k1_);

  combine(stage_, u_, 0.5 * h, k1_);
  damp(stage_, 0.5 * h, true);
  dynamics_.tendency(stage_, k2_);

  ModelState half_damped = u_;
  damp(half_damped, 0.5 * h, true);
  combine(stage_, half_damped, 0.5 * h, k2_);
  dynamics_.tendency(stage_, k3_);

  ModelState full_damped = u_;
  damp(full_damped, h, true);
  damp(k3_, 0.5 * h, false);
  combine(stage_, full_damped, h, k3_);
  dynamics_.tendency(stage_, k4_);

  // u+ = E(h) u + (h/6) (E(h) k1 + 2 E(h/2) (k2 + k3) + k4); k3 already
  // carries E(h/2), so E(h/2) k2 + k3_damped is formed, then k1 by E(h).
  damp(k2_, 0.5 * h, false);
  damp(k1_, h, false);
  for (std::size_t i = 0; i < n; ++i) {
    u_.vorticity[i] = full_damped.vorticity[i] +
                      h / 6 * (k1_.vorticity[i] + 2.0 * (k2_.vorticity[i] + k3_.vorticity[i]) + k4_.vorticity[i]);
    u_.divergence[i] = full_damped.divergence[i] + h / 6 * (k1_.divergence[i] + 2.0 * (k2_.divergence[i] + k3_.divergence[i]) +
                                                           k4_.divergence[i]);
    u_.geopotential[i] = full_damped.geopotential[i] + h / 6 * (k1_.geopotential[i] +
                                                               2.0 * (k2_.geopotential[i] + k3_.geopotential[i]) +
                                                               k4_.geopotential[i]);
  }
  ++steps_;
}

} // namespace sphsw::spectral
