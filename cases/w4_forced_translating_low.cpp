// W4: forced nonlinear system with a translating low
// (Williamson et al. 1992, section 3, case 4; the flow of Browning et al.
// 1989).
//
// A low of stream function psi' = psi0 exp(-sigma (1 - C) / (1 + C)),
// C = n . e(t), whose centre e(t) (at lat_c, lon_c + u0 t / a) moves east at
// the angular rate u0 / a, on the zonal jet ubar = u0 sin^14(2 theta):
//   u = ubar - psi'_theta / a,  v = psi'_lambda / (a cos theta),
//   i.e. U = ubar e_lambda + n x grad_s psi',
//   g h = g h0 - int_{-pi/2}^{theta} (a f + ubar tan t) ubar dt + f psi',
// with f = 2 Omega sin theta, sigma = (2 a / 1e6)^2 (a low of about 1000 km
// e-folding radius), psi0 = -0.03 g h0 / f0, f0 = 2 Omega sin(pi / 4). The
// jet is in nonlinear balance, the low only in linear balance (f psi'), and
// the pattern translates, so this is no solution of the shallow water
// equations: the forcing is the residual of the unforced equations on these
// fields (the paper's definition), so that they solve the forced equations
// exactly. In the solver's Cartesian form (docs/design/method.md, "Forcing"):
//   F = P(dU/dt + (U . grad) U) + f n x U + grad_s(g h)
//   S = dh/dt + U . grad_s h + h div_s U,   div_s U = 0 here
// (the jet depends on latitude only and runs along the latitude circles,
// n x grad psi' has no divergence), P the projection onto the tangent plane.
//
// Every derivative below is of these formulas, by hand, in Cartesian
// vectors: with s = sin theta = n_z, c = cos theta, and for a tangent
// direction w (dn = w / a):
//   ubar e_lambda = B(s) (z x n),  B = u0 2^14 s^14 c^13 = ubar / c,
//   B'(s) = u0 2^14 s^13 c^11 (14 c^2 - 13 s^2),
//   psi' = G(C),  G' = G 2 sigma / (1 + C)^2,  G'' = G' (2 sigma / (1 + C)^2 - 2 / (1 + C)),
//   grad_s C = (e - C n) / a,  n x grad_s psi' = (G' / a) n x e,
//   d_w U = B' (w_z / a) (z x n) + B (z x w) / a + G'' (w . e) / a^2 (n x e) + G' (w x e) / a^2,
//   dU/dt = G'' (n . de/dt) / a (n x e) + G' (n x de/dt) / a,  de/dt = (u0 / a) z x e,
//   grad_s(g h) = (2 Omega G - (2 Omega a + B) s B) (z - s n) / a + 2 Omega s G' (e - C n) / a,
//   d(g h)/dt = 2 Omega s G' (n . de/dt).
// The balance integral is a polynomial in c: with x = cos t,
//   (a f + ubar tan t) ubar dt = -(2 Omega a u0 2^14 x^14 (1 - x^2)^7 + u0^2 2^28 x^27 (1 - x^2)^14) dx,
// integrated from x = 0 (t = -pi/2) by Gauss-Legendre panels (exact for
// these degrees up to round-off). tests/cases/test_residuals.cpp checks F
// and S against centred differences of the unforced equations, which do
// not use any of this.
#include "cases/case_options.hpp"
#include "cases/gauss_legendre.hpp"
#include "cases/registry.hpp"
#include "cases/sphere_coordinates.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace sphsw {
namespace {

constexpr double two_to_14 = 16384.0;

class ForcedTranslatingLow final : public Case {
public:
  explicit ForcedTranslatingLow(const CatalogEntry& entry)
      : Case(entry, {}), u0(parameter("u0")), gh0(parameter("gh0")), lon_c(parameter("lon_c")),
        lat_c(parameter("lat_c")), sigma(std::pow(2 * earth::radius / parameter("low_scale"), 2)),
        psi0(-parameter("low_strength") * gh0 / (2 * earth::rotation_rate * std::sin(std::numbers::pi / 4))) {}

  Vec3 rotation_vector() const override { return {0, 0, earth::rotation_rate}; }

  double depth(const Vec3& X) const override { return exact_depth(0.0, X); }
  Vec3 velocity(const Vec3& X) const override { return exact_velocity(0.0, X); }

  bool has_exact_solution() const override { return true; }
  double exact_depth(double t, const Vec3& X) const override {
    const Vec3 n = X.normalized();
    const Low L = low(t, n);
    return (gh0 - balance_integral(n) + 2 * earth::rotation_rate * n.z() * L.G) / earth::gravity;
  }
  Vec3 exact_velocity(double t, const Vec3& X) const override {
    const Vec3 n = X.normalized();
    const Low L = low(t, n);
    return jet(n).B * z_.cross(n) + (L.G1 / earth::radius) * n.cross(L.e);
  }
  // zeta = (ubar tan theta - d ubar / d theta) / a + lap_s psi', with
  // |grad_s C|^2 = (1 - C^2) / a^2 and lap_s C = -2 C / a^2 (C is of degree 1).
  double exact_vorticity(double t, const Vec3& X) const override {
    const Vec3 n = X.normalized();
    const Low L = low(t, n);
    const double s = n.z(), c = std::sqrt(std::max(0.0, 1 - s * s));
    const double jet_zeta = u0 * two_to_14 * std::pow(s, 13) * std::pow(c, 13) * (15 * s * s - 14 * c * c) / earth::radius;
    const double a2 = earth::radius * earth::radius;
    return jet_zeta + (L.G2 * (1 - L.C * L.C) - 2 * L.C * L.G1) / a2;
  }

  Vec3 momentum_forcing(double t, const Vec3& X) const override { return forcing(t, X).momentum; }
  double depth_forcing(double t, const Vec3& X) const override { return forcing(t, X).depth; }

  // Both sources of one low and jet evaluation (their exp and pow are most
  // of the cost).
  Forcing forcing(double t, const Vec3& X) const override {
    const Vec3 n = X.normalized();
    const double a = earth::radius, W = earth::rotation_rate, s = n.z();
    const Low L = low(t, n);
    const Jet J = jet(n);
    const Vec3 nxe = n.cross(L.e);
    const Vec3 U = J.B * z_.cross(n) + (L.G1 / a) * nxe;
    const Vec3 grad_gh = grad_geopotential(n, L, J);
    const Vec3 dU_dt = (L.G2 * n.dot(L.e_dot) / a) * nxe + (L.G1 / a) * n.cross(L.e_dot);
    const Vec3 dU_along_U = (J.B1 * U.z() / a) * z_.cross(n) + (J.B / a) * z_.cross(U) +
                            (L.G2 * U.dot(L.e) / (a * a)) * nxe + (L.G1 / (a * a)) * U.cross(L.e);
    const Vec3 acceleration = dU_dt + dU_along_U;
    const Vec3 tangent_acceleration = acceleration - acceleration.dot(n) * n;
    const double dgh_dt = 2 * W * s * L.G1 * n.dot(L.e_dot);
    return {tangent_acceleration + 2 * W * s * n.cross(U) + grad_gh, (dgh_dt + U.dot(grad_gh)) / earth::gravity};
  }

private:
  std::map<std::string, double> derived_parameters() const override { return {{"sigma", sigma}, {"psi0", psi0}}; }

  // The low at time t seen from n: its centre e, de/dt, C = n . e and G, G', G''.
  struct Low {
    Vec3 e, e_dot;
    double C = 0, G = 0, G1 = 0, G2 = 0;
  };
  Low low(double t, const Vec3& n) const {
    Low L;
    centre_at(t);
    L.e = centre_.e;
    L.e_dot = centre_.e_dot;
    L.C = n.dot(L.e);
    const double q = 1 + L.C;
    // exp underflows to 0 for C < -0.64 already; G' and G'' are then 0 too
    // (not 0 * inf at the antipode).
    L.G = q > 0 ? psi0 * std::exp(-sigma * (1 - L.C) / q) : 0.0;
    if (L.G == 0.0) return L;
    L.G1 = L.G * 2 * sigma / (q * q);
    L.G2 = L.G1 * (2 * sigma / (q * q) - 2 / q);
    return L;
  }

  // The low's centre and its velocity at t, kept for the last t asked: the
  // solver asks for the forcing of every particle at one time, and the
  // centre's sine and cosine (the same numbers for all) were about a third
  // of the forcing's cost (perf, N = 10242). sphsw runs one thread per rank.
  struct Centre {
    double t = std::numeric_limits<double>::quiet_NaN();
    Vec3 e, e_dot;
  };
  void centre_at(double t) const {
    if (t == centre_.t) return;
    const double lon = lon_c + u0 * t / earth::radius;
    centre_.e = point_on_sphere(lon, lat_c, 1.0);
    centre_.e_dot = (u0 / earth::radius) * z_.cross(centre_.e);
    centre_.t = t;
  }
  mutable Centre centre_;
  mutable struct {
    double z = std::numeric_limits<double>::quiet_NaN(), value = 0; // sin(latitude), the integral there
  } balance_;                                                        // balance_integral()'s last

  // The jet: B = ubar / cos theta and B' = dB/ds.
  struct Jet {
    double B = 0, B1 = 0;
  };
  Jet jet(const Vec3& n) const {
    const double s = n.z(), c = std::sqrt(std::max(0.0, 1 - s * s));
    const double s13 = std::pow(s, 13), c11 = std::pow(c, 11);
    return {u0 * two_to_14 * s13 * s * c11 * c * c, u0 * two_to_14 * s13 * c11 * (14 * c * c - 13 * s * s)};
  }

  Vec3 grad_geopotential(const Vec3& n, const Low& L, const Jet& J) const {
    const double a = earth::radius, W = earth::rotation_rate, s = n.z();
    return ((2 * W * L.G - (2 * W * a + J.B) * s * J.B) / a) * (z_ - s * n) +
           (2 * W * s * L.G1 / a) * (L.e - L.C * n);
  }

  // int_{-pi/2}^{theta} (a f + ubar tan t) ubar dt, as the polynomial integral in x = cos t.
  // It depends on n.z() alone; the last value is kept, as a row of a
  // lon-lat grid (sphsw reference) asks for one latitude 360 times running:
  // the integral was most of a W4 reference's cost.
  double balance_integral(const Vec3& n) const {
    if (n.z() == balance_.z) return balance_.value;
    balance_.z = n.z();
    balance_.value = balance_integral_at(n.z());
    return balance_.value;
  }
  double balance_integral_at(double z) const {
    const double c = std::sqrt(std::max(0.0, 1 - z * z));
    const double k1 = 2 * earth::rotation_rate * earth::radius * u0 * two_to_14, k2 = u0 * u0 * two_to_14 * two_to_14;
    auto integrand = [&](double x) {
      const double x2 = x * x, r = 1 - x2, r7 = std::pow(r, 7);
      return k1 * std::pow(x2, 7) * r7 + k2 * std::pow(x2, 13) * x * r7 * r7;
    };
    // Degree 41 in x: the 10-point rule on 8 panels of width <= 1/8 is exact
    // to round-off (its error term scales as (width / 2)^20).
    constexpr int panels = 8;
    double sum = 0;
    for (int k = 0; k < panels; ++k) sum += gauss_legendre(integrand, c * k / panels, c * (k + 1) / panels);
    return -sum;
  }

  // Jet speed u0 [m/s], g h0 [m^2/s^2], the low's initial centre (lon_c,
  // lat_c) [rad]: the catalog's [parameters]; sigma = (2 a / low_scale)^2,
  // psi0 = -low_strength g h0 / f0 [m^2/s], derived.
  const double u0, gh0, lon_c, lat_c, sigma, psi0;
  const Vec3 z_{0, 0, 1};
};

const bool registered = register_case("W4", [](const CatalogEntry& entry, const CaseOptions& o) -> std::unique_ptr<Case> {
  reject_perturbed(o, entry);
  reject_alpha(o, entry);
  return std::make_unique<ForcedTranslatingLow>(entry);
});

} // namespace
} // namespace sphsw
