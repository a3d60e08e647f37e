#include "reference/spectral/semi_implicit_leapfrog.hpp"

#include <cmath>
#include <utility>

namespace sphsw::spectral {

SemiImplicitLeapfrog::SemiImplicitLeapfrog(ShallowWaterDynamics& dynamics, double dt, Dissipation dissipation,
                                           TimeFilter filter, double mean_geopotential)
    : dynamics_(dynamics), dt_(dt), dissipation_(dissipation), filter_(filter),
      mean_geopotential_(mean_geopotential) {}

void SemiImplicitLeapfrog::start(const ModelState& initial) {
  const Truncation& t = dynamics_.transform().truncation();
  current_ = initial;
  previous_ = initial;
  next_ = ModelState::zeros(t);
  rate_ = ModelState::zeros(t);
  steps_ = 0;
}

void SemiImplicitLeapfrog::step() {
  if (steps_ == 0) {
    leapfrog(dt_); // previous_ == current_: a semi-implicit forward step
  } else {
    leapfrog(2 * dt_);
    if (filter_.nu > 0) filter();
  }
  std::swap(previous_, current_);
  std::swap(current_, next_);
  ++steps_;
}

void SemiImplicitLeapfrog::filter() {
  auto apply = [this](const Coefficients& minus, Coefficients& now, Coefficients& plus) {
    for (std::size_t i = 0; i < now.size(); ++i) {
      const Complex d = 0.5 * filter_.nu * (minus[i] - 2.0 * now[i] + plus[i]);
      now[i] += filter_.alpha * d;
      plus[i] -= (1.0 - filter_.alpha) * d;
    }
  };
  apply(previous_.vorticity, current_.vorticity, next_.vorticity);
  apply(previous_.divergence, current_.divergence, next_.divergence);
  apply(previous_.geopotential, current_.geopotential, next_.geopotential);
}

void SemiImplicitLeapfrog::leapfrog(double Delta) {
  const Truncation& t = dynamics_.transform().truncation();
  const double a = dynamics_.transform().radius();
  const double half = 0.5 * Delta, Pbar = mean_geopotential_;
  dynamics_.tendency(current_, rate_);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double L = t.laplacian_eigenvalue(i) / (a * a);
    const Complex A = previous_.divergence[i] + Delta * (rate_.divergence[i] - L * current_.geopotential[i]) +
                      half * L * previous_.geopotential[i];
    const Complex B = previous_.geopotential[i] + Delta * (rate_.geopotential[i] + Pbar * current_.divergence[i]) -
                      half * Pbar * previous_.divergence[i];
    next_.divergence[i] = (A + half * L * B) / (1.0 + half * half * L * Pbar);
    next_.geopotential[i] = B - half * Pbar * next_.divergence[i];
    next_.vorticity[i] = previous_.vorticity[i] + Delta * rate_.vorticity[i];
  }
  if (!dissipation_.active()) return;
  // Dissipation, implicit over Delta, of zeta, delta and Phi + Phi_s.
  const Coefficients& Ps = dynamics_.surface_geopotential();
  dissipation_.apply(next_.vorticity, t, Delta, a);
  dissipation_.apply(next_.divergence, t, Delta, a);
  for (std::size_t i = 0; i < t.size(); ++i) next_.geopotential[i] += Ps[i];
  dissipation_.apply(next_.geopotential, t, Delta, a);
  for (std::size_t i = 0; i < t.size(); ++i) next_.geopotential[i] -= Ps[i];
}

} // namespace sphsw::spectral
