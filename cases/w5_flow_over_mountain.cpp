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
  explicit FlowOverMountain(const CatalogEntry& entry)
      : Case(entry, {}), u0(parameter("u0")), h0(parameter("h0")), hs0(parameter("hs0")), R(parameter("R")) {}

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

private:
  // Wind u0 [m/s], free surface h0 and mountain height hs0 [m], mountain
  // radius R = pi/9 [rad]: the catalog's [parameters].
  const double u0, h0, hs0, R;
};

const bool registered = register_case("W5", [](const CatalogEntry& entry, const CaseOptions& o) -> std::unique_ptr<Case> {
  reject_perturbed(o, entry);
  require_zero_alpha(o, entry);
  return std::make_unique<FlowOverMountain>(entry);
});

} // namespace
} // namespace sphsw
