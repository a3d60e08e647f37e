// The continuous shallow water equations evaluated on a case's fields by
// fourth-order central differences, for the residual tests.
//
// At a point X with tangent frame (e1, e2, n), derivatives along the
// surface are taken along the geodesics X(s e_k) = a (cos(s/a) n + sin(s/a) e_k),
// whose first derivative at s = 0 is the surface derivative whatever the
// chart's curvature. With D_k the difference quotient along e_k:
//   grad_s q   = sum_k e_k D_k q
//   div_s F    = sum_k e_k . D_k F          (F a tangent 3-vector field)
//   (u . grad) U = sum_k (u . e_k) D_k U     (ambient; its normal part is the
//                                            centripetal -|u|^2/a n, removed by P)
//   zeta       = e2 . D_1 U - e1 . D_2 U
// Momentum (Cartesian form, docs/design/method.md, tangent part):
//   R_u = P(dU/dt + (U . grad) U) + f n x U + g grad_s(h + hs),  f = 2 Omega_vec . n
// Continuity: R_h = dh/dt + div_s(h U). Advection (W1): R_h = dh/dt + U . grad_s h.
// A forced case (terms().forcing, W4) solves the forced equations: its
// sources F and S are subtracted, R_u - F and R_h - S, so the differences
// check the case's analytic forcing without using its derivation.
#pragma once

#include <type_traits>

#include "cases/case.hpp"

#include <cmath>

namespace sphsw::residual {

struct Frame {
  Vec3 n, e1, e2;
};

inline Frame frame_at(const Vec3& X) {
  Frame f;
  f.n = X.normalized();
  const Vec3 ref = std::abs(f.n.z()) < 0.9 ? Vec3(0, 0, 1) : Vec3(1, 0, 0);
  f.e1 = ref.cross(f.n).normalized();
  f.e2 = f.n.cross(f.e1);
  return f;
}

// Point at geodesic distance s from X along the unit tangent e.
inline Vec3 along(const Frame& f, const Vec3& e, double s) {
  const double r = s / earth::radius;
  return earth::radius * (std::cos(r) * f.n + std::sin(r) * e);
}

// Fourth-order central difference of g(s) at s = 0 with step d.
// The four samples are named values, not temporaries of one Eigen
// expression: of those GCC 12 reports -Wmaybe-uninitialized (a false
// positive inside Eigen's packet loads) at every use.
template <class G>
auto derivative(G&& g, double d) {
  using Value = std::decay_t<decltype(g(d))>;
  const Value far_left = g(-2 * d), left = g(-d), right = g(d), far_right = g(2 * d);
  return Value((far_left - 8.0 * left + 8.0 * right - far_right) / (12 * d));
}

struct Residual {
  Vec3 momentum = Vec3::Zero();
  double mass = 0;
  double momentum_scale = 0, mass_scale = 0; // the largest single term
  double vorticity_fd = 0, vorticity_exact = 0;
};

// Residuals of the exact solution of 'c' at (t, X): spatial step d [m],
// time step tau [s]. For advection-only cases only 'mass' (the advection
// equation) is meaningful.
inline Residual evaluate(const Case& c, double t, const Vec3& X, double d, double tau) {
  const Frame f = frame_at(X);
  const bool advection = !c.terms().momentum;
  auto U = [&](double s, const Vec3& Y) { return advection ? c.prescribed_velocity(s, Y) : c.exact_velocity(s, Y); };
  auto h = [&](double s, const Vec3& Y) { return c.exact_depth(s, Y); };
  auto surface = [&](double s, const Vec3& Y) { return c.exact_depth(s, Y) + c.topography(Y); };
  const Vec3 U0 = U(t, X);
  const double h0 = h(t, X);
  const Vec3 e[2] = {f.e1, f.e2};
  Vec3 dU[2];
  double dh[2], ds[2], dflux[2];
  for (int k = 0; k < 2; ++k) {
    dU[k] = derivative([&](double s) -> Vec3 { return U(t, along(f, e[k], s)); }, d);
    dh[k] = derivative([&](double s) { return h(t, along(f, e[k], s)); }, d);
    ds[k] = derivative([&](double s) { return surface(t, along(f, e[k], s)); }, d);
    dflux[k] = derivative([&](double s) {
      const Vec3 Y = along(f, e[k], s);
      return h(t, Y) * U(t, Y).dot(e[k]);
    }, d);
  }
  const Vec3 dUdt = derivative([&](double s) -> Vec3 { return U(t + s, X); }, tau);
  const double dhdt = derivative([&](double s) { return h(t + s, X); }, tau);
  auto P = [&](const Vec3& v) -> Vec3 { return v - v.dot(f.n) * f.n; };

  Residual r;
  const double u1 = U0.dot(f.e1), u2 = U0.dot(f.e2);
  if (advection) {
    const double adv = u1 * dh[0] + u2 * dh[1];
    r.mass = dhdt + adv;
    r.mass_scale = std::max(std::abs(dhdt), U0.norm() * std::hypot(dh[0], dh[1]));
  } else {
    const Vec3 local = P(dUdt), adv = P(u1 * dU[0] + u2 * dU[1]);
    const Vec3 coriolis = 2 * c.rotation_vector().dot(f.n) * f.n.cross(U0);
    const Vec3 pressure = earth::gravity * (ds[0] * f.e1 + ds[1] * f.e2);
    const Vec3 forcing = c.terms().forcing ? c.momentum_forcing(t, X) : Vec3::Zero();
    r.momentum = local + adv + coriolis + pressure - forcing;
    r.momentum_scale = std::max({local.norm(), adv.norm(), coriolis.norm(), pressure.norm(), forcing.norm()});
    const double div = dflux[0] + dflux[1];
    const double source = c.terms().forcing ? c.depth_forcing(t, X) : 0.0;
    r.mass = dhdt + div - source;
    // A steady zonal flow has every term zero (it runs along the depth
    // contours), so the scale is what the terms would be if it did not:
    // |U| |grad h| and h |U| / a.
    const double grad_h = std::hypot(dh[0], dh[1]);
    r.mass_scale = std::max({std::abs(dhdt), U0.norm() * grad_h, h0 * U0.norm() / earth::radius, std::abs(source)});
  }
  r.vorticity_fd = f.e2.dot(dU[0]) - f.e1.dot(dU[1]);
  r.vorticity_exact = c.exact_vorticity(t, X);
  return r;
}

} // namespace sphsw::residual
