// W3: steady state nonlinear zonal geostrophic flow with compact support
// (Williamson et al. 1992, section 3, case 3).
//
// In coordinates rotated so that the pole is k(alpha), the zonal wind is
//   u'(th') = u0 b(x) b(xe - x) exp(4 / xe),  x = xe (th' - th_b) / (th_e - th_b),
// b(s) = exp(-1/s) for s > 0, else 0, and the balanced depth is
//   g h = g h0 - int_{-pi/2}^{th'} a u'(s) (2 Omega sin s + u'(s) tan s / a) ds,
// with Omega_vec = Omega k(alpha), so that the state is steady for every
// alpha. The integral is tabulated by composite 10-point Gauss-Legendre over
// the support (the integrand is smooth and vanishes with all its derivatives
// at both ends), accurate to round-off.
#include "cases/case_options.hpp"
#include "cases/gauss_legendre.hpp"
#include "cases/registry.hpp"
#include "cases/sphere_coordinates.hpp"

#include <array>
#include <cmath>
#include <vector>

namespace sphsw {
namespace {

class CompactZonalFlow final : public Case {
public:
  CompactZonalFlow(const CatalogEntry& entry, double alpha)
      : Case(entry, {alpha, {}}), u0(parameter("u0")), gh0(parameter("gh0")), xe(parameter("xe")),
        th_b(parameter("th_b")), th_e(parameter("th_e")), k_(tilted_axis(alpha)) {
    edges_.resize(panels + 1);
    cumulative_.assign(panels + 1, 0.0);
    for (int i = 0; i <= panels; ++i) edges_[i] = th_b + (th_e - th_b) * i / panels;
    for (int i = 0; i < panels; ++i)
      cumulative_[i + 1] = cumulative_[i] + gauss_legendre([this](double s) { return integrand(s); }, edges_[i], edges_[i + 1]);
  }

  Vec3 rotation_vector() const override { return earth::rotation_rate * k_; }

  double depth(const Vec3& X) const override {
    return (gh0 - balance_integral(rotated_latitude(X))) / earth::gravity;
  }
  // u' along the rotated east, (k x n) / |k x n|, with |k x n| = cos th'.
  Vec3 velocity(const Vec3& X) const override {
    const Vec3 n = X / X.norm();
    const Vec3 kn = k_.cross(n);
    const double u = zonal_wind(rotated_latitude(X));
    return u == 0.0 ? Vec3::Zero() : Vec3(u / kn.norm() * kn);
  }

  bool has_exact_solution() const override { return true; }
  double exact_depth(double, const Vec3& X) const override { return depth(X); }
  Vec3 exact_velocity(double, const Vec3& X) const override { return velocity(X); }
  // zeta = -(1 / (a cos th')) d(u' cos th')/dth' = (u' tan th' - du'/dth') / a.
  double exact_vorticity(double, const Vec3& X) const override {
    const double th = rotated_latitude(X);
    const double u = zonal_wind(th);
    if (u == 0.0) return 0.0;
    const double x = xe * (th - th_b) / (th_e - th_b);
    const double du = u * (1 / (x * x) - 1 / ((xe - x) * (xe - x))) * xe / (th_e - th_b);
    return (u * std::tan(th) - du) / earth::radius;
  }

private:
  static constexpr int panels = 400;
  // u0 = 2 pi a / (12 days), g h0, the jet's xe and its support (th_b, th_e)
  // = (-pi/6, pi/2): the catalog's [parameters].
  const double u0, gh0, xe, th_b, th_e;

  // th' = latitude about k(alpha), from atan2 (accurate near the rotated poles).
  double rotated_latitude(const Vec3& X) const {
    const Vec3 n = X / X.norm();
    return std::atan2(k_.dot(n), k_.cross(n).norm());
  }
  static double b(double s) { return s > 0 ? std::exp(-1 / s) : 0.0; }
  double zonal_wind(double th) const {
    const double x = xe * (th - th_b) / (th_e - th_b);
    return u0 * b(x) * b(xe - x) * std::exp(4 / xe);
  }
  // a u' (2 Omega sin s + u' tan s / a).
  double integrand(double s) const {
    const double u = zonal_wind(s);
    if (u == 0.0) return 0.0;
    return earth::radius * u * (2 * earth::rotation_rate * std::sin(s) + u * std::tan(s) / earth::radius);
  }
  double balance_integral(double th) const {
    if (th <= th_b) return 0.0;
    if (th >= th_e) return cumulative_.back();
    const auto i = std::min<std::size_t>(static_cast<std::size_t>((th - th_b) / (th_e - th_b) * panels), panels - 1);
    return cumulative_[i] + gauss_legendre([this](double s) { return integrand(s); }, edges_[i], th);
  }

  Vec3 k_;
  std::vector<double> edges_, cumulative_;
};

const bool registered = register_case("W3", [](const CatalogEntry& entry, const CaseOptions& o) -> std::unique_ptr<Case> {
  reject_perturbed(o, entry);
  return std::make_unique<CompactZonalFlow>(entry, checked_alpha(o, entry));
});

} // namespace
} // namespace sphsw
