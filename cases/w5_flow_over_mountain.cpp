// W5: zonal flow over an isolated mountain
// (Williamson et al. 1992, section 3, case 5).
#include "cases/case_options.hpp"
#include "cases/registry.hpp"
#include "cases/sphere_coordinates.hpp"

#include <cmath>
#include <numbers>

namespace sphsw {
namespace {

constexpr double pi = std::numbers::pi;

class FlowOverMountain final : public Case {
public:
  std::string id() const override { return "W5"; }
  std::string title() const override { return "Zonal flow over an isolated mountain"; }
  std::string source() const override { return "Williamson et al. 1992, J. Comput. Phys. 102, sec. 3 case 5"; }
  PhysicsTerms terms() const override { return {true, true, true}; }
  std::map<std::string, double> parameters() const override {
    return {{"alpha", 0.0}, {"u0", u0}, {"h0", h0}, {"hs0", hs0}, {"R", R}};
  }
  Vec3 rotation_vector() const override { return {0, 0, earth::rotation_rate}; }

  double topography(const Vec3& X) const override {
    const double dla = longitude(X) - 1.5 * pi, dth = latitude(X) - pi / 6;
    // Distance in longitude-latitude space, as the case prescribes.
    const double r = std::sqrt(std::min(R * R, dla * dla + dth * dth));
    return hs0 * (1 - r / R);
  }
  double depth(const Vec3& X) const override {
    const double s = std::sin(latitude(X));
    const double surface = h0 - (earth::radius * earth::rotation_rate * u0 + 0.5 * u0 * u0) * s * s / earth::gravity;
    return surface - topography(X);
  }
  Vec3 velocity(const Vec3& X) const override {
    return (u0 / earth::radius) * Vec3(0, 0, 1).cross(X); // u = u0 cos(theta)
  }

  double default_days() const override { return 15; }
  std::vector<double> default_output_days() const override { return {5, 10, 15}; }

  static constexpr double u0 = 20.0, h0 = 5960.0, hs0 = 2000.0, R = pi / 9;
};

const bool registered = register_case({"W5", "Zonal flow over an isolated mountain", "",
                                        [](const CaseOptions& o) -> std::unique_ptr<Case> {
                                          reject_perturbed(o, "W5");
                                          if (o.alpha && *o.alpha != 0.0)
                                            throw std::invalid_argument("case W5 is defined for alpha = 0 only");
                                          return std::make_unique<FlowOverMountain>();
                                        }});

} // namespace
} // namespace sphsw
