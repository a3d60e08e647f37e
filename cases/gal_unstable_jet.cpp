// GAL: barotropically unstable mid-latitude jet
// (Galewsky, Scott & Polvani 2004, Tellus A 56, 429-440, sec. 3).
#include "cases/case_options.hpp"
#include "cases/gauss_legendre.hpp"
#include "cases/registry.hpp"
#include "cases/sphere_coordinates.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace sphsw {
namespace {

constexpr double pi = std::numbers::pi;

class UnstableJet final : public Case {
public:
  UnstableJet(const CatalogEntry& entry, bool perturbed)
      : Case(entry, {{}, perturbed}), u_max(parameter("u_max")), th0(parameter("th0")), th1(parameter("th1")),
        mean_depth(parameter("mean_depth")), h_hat(parameter("h_hat")), alpha(parameter("perturbation_alpha")),
        beta(parameter("perturbation_beta")), th2(parameter("th2")), perturbed_(perturbed) {
    // Cumulative balance integral at panel edges across the jet; the
    // integrand vanishes outside (th0, th1).
    edges_.resize(panels + 1);
    cumulative_.assign(panels + 1, 0.0);
    for (int k = 0; k <= panels; ++k) edges_[k] = th0 + (th1 - th0) * k / panels;
    for (int k = 0; k < panels; ++k)
      cumulative_[k + 1] = cumulative_[k] + gauss_legendre([this](double s) { return integrand(s); }, edges_[k], edges_[k + 1]);
    // Global mean of the balanced depth, (1/2) int h cos th dth, set to
    // mean_depth: h0 = mean_depth + (1/(2g)) int_{-pi/2}^{pi/2} I(th) cos th dth,
    // with I = int_{-pi/2}^{th} a u (f + u tan s / a) ds (zero south of th0,
    // I(th1) north of th1).
    double mean_integral = cumulative_.back() * (1.0 - std::sin(th1));
    for (int k = 0; k < panels; ++k)
      mean_integral += gauss_legendre([this](double s) { return balance_integral(s) * std::cos(s); }, edges_[k], edges_[k + 1]);
    h0_ = mean_depth + 0.5 * mean_integral / earth::gravity;
  }

  Vec3 rotation_vector() const override { return {0, 0, earth::rotation_rate}; }

  double depth(const Vec3& X) const override {
    const double th = latitude(X);
    double h = h0_ - balance_integral(th) / earth::gravity;
    if (perturbed_) {
      double la = longitude(X);
      if (la > pi) la -= 2 * pi; // the perturbation is centred on la = 0, la in (-pi, pi]
      h += h_hat * std::cos(th) * std::exp(-(la / alpha) * (la / alpha)) *
           std::exp(-((th2 - th) / beta) * ((th2 - th) / beta));
    }
    return h;
  }
  Vec3 velocity(const Vec3& X) const override {
    return zonal_wind(latitude(X)) * east_unit(longitude(X));
  }

  // The unperturbed jet is an exact steady state.
  bool has_exact_solution() const override { return !perturbed_; }
  double exact_depth(double, const Vec3& X) const override { return depth(X); }
  Vec3 exact_velocity(double, const Vec3& X) const override { return velocity(X); }
  // zeta = -(1 / (a cos th)) d(u cos th)/dth = (u tan th - du/dth) / a.
  double exact_vorticity(double, const Vec3& X) const override {
    const double th = latitude(X);
    if (th <= th0 || th >= th1) return 0.0;
    const double q = (th - th0) * (th - th1);
    const double du = -zonal_wind(th) * (2 * th - th0 - th1) / (q * q);
    return (zonal_wind(th) * std::tan(th) - du) / earth::radius;
  }

protected:
  // h0, set by the mean depth, is written with the catalog's parameters.
  std::map<std::string, double> derived_parameters() const override { return {{"h0", h0_}}; }

private:
  static constexpr int panels = 400;
  // The jet u_max [m/s] between th0 = pi/7 and th1 = pi/2 - th0, the global
  // mean depth [m], and the perturbation's height h_hat [m], widths alpha =
  // 1/3, beta = 1/15 and latitude th2 = pi/4: the catalog's [parameters]
  // (the widths as perturbation_alpha and perturbation_beta, because "alpha"
  // names the rotation angle of W1-W3 everywhere else: labels, reference
  // lookup).
  const double u_max, th0, th1, mean_depth, h_hat, alpha, beta, th2;

  double zonal_wind(double th) const {
    if (th <= th0 || th >= th1) return 0.0;
    const double e_n = std::exp(-4.0 / ((th1 - th0) * (th1 - th0)));
    return u_max / e_n * std::exp(1.0 / ((th - th0) * (th - th1)));
  }
  // a u (f + u tan th / a), the integrand of the gradient-wind balance.
  double integrand(double th) const {
    const double u = zonal_wind(th);
    return earth::radius * u * (2 * earth::rotation_rate * std::sin(th) + u * std::tan(th) / earth::radius);
  }
  // I(th) = int_{-pi/2}^{th} integrand: the tabulated panels plus one
  // Gauss-Legendre panel for the rest.
  double balance_integral(double th) const {
    if (th <= th0) return 0.0;
    if (th >= th1) return cumulative_.back();
    const auto k = static_cast<std::size_t>((th - th0) / (th1 - th0) * panels);
    const std::size_t kk = std::min<std::size_t>(k, panels - 1);
    return cumulative_[kk] + gauss_legendre([this](double s) { return integrand(s); }, edges_[kk], th);
  }

  bool perturbed_;
  double h0_ = 0;
  std::vector<double> edges_, cumulative_;
};

const bool registered = register_case("GAL", [](const CatalogEntry& entry, const CaseOptions& o) -> std::unique_ptr<Case> {
  reject_alpha(o, entry);
  // --perturbed selects the unstable case; the default is the first variant's.
  const bool perturbed = o.perturbed ? *o.perturbed : entry.variants.front().options.perturbed.value_or(false);
  return std::make_unique<UnstableJet>(entry, perturbed);
});

} // namespace
} // namespace sphsw
