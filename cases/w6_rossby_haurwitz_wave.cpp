// W6: Rossby-Haurwitz wave of wavenumber 4
// (Williamson et al. 1992, section 3, case 6).
#include "cases/case_options.hpp"
#include "cases/registry.hpp"
#include "cases/sphere_coordinates.hpp"

#include <cmath>

namespace sphsw {
namespace {

class RossbyHaurwitzWave final : public Case {
public:
  explicit RossbyHaurwitzWave(const CatalogEntry& entry)
      : Case(entry, {}), omega(parameter("omega")), K(parameter("K")), R(parameter("R")), h0(parameter("h0")) {}

  Vec3 rotation_vector() const override { return {0, 0, earth::rotation_rate}; }

  double depth(const Vec3& X) const override {
    const double th = latitude(X), la = longitude(X), c = std::cos(th), c2 = c * c;
    const double W = earth::rotation_rate, cR = std::pow(c, R), c2R = cR * cR;
    // The cos^(-2) term of the sheet is multiplied out (cos^(2R-2)) so the
    // expression stays finite at the poles.
    const double A = 0.5 * omega * (2 * W + omega) * c2 +
                     0.25 * K * K * (c2R * ((R + 1) * c2 + (2 * R * R - R - 2)) - 2 * R * R * std::pow(c, 2 * R - 2));
    const double B = 2 * (W + omega) * K / ((R + 1) * (R + 2)) * cR * ((R * R + 2 * R + 2) - (R + 1) * (R + 1) * c2);
    const double C = 0.25 * K * K * c2R * ((R + 1) * c2 - (R + 2));
    const double a2 = earth::radius * earth::radius;
    return (earth::gravity * h0 + a2 * (A + B * std::cos(R * la) + C * std::cos(2 * R * la))) / earth::gravity;
  }
  Vec3 velocity(const Vec3& X) const override {
    const double th = latitude(X), la = longitude(X), c = std::cos(th), s = std::sin(th);
    const double a = earth::radius, cR1 = std::pow(c, R - 1);
    const double u = a * omega * c + a * K * cR1 * (R * s * s - c * c) * std::cos(R * la);
    const double v = -a * K * R * cR1 * s * std::sin(R * la);
    return tangent_wind(X, u, v);
  }

private:
  // omega, K [1/s], wavenumber R, h0 [m]: the catalog's [parameters].
  const double omega, K, R, h0;
};

const bool registered = register_case("W6", [](const CatalogEntry& entry, const CaseOptions& o) -> std::unique_ptr<Case> {
  reject_perturbed(o, entry);
  require_zero_alpha(o, entry);
  return std::make_unique<RossbyHaurwitzWave>(entry);
});

} // namespace
} // namespace sphsw
