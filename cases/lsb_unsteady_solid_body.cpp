// LSB: unsteady solid-body rotation over polar topography
// (Laeuter, Handorf & Dethloff 2005, J. Comput. Phys. 210, 535-553, sec. 4.2).
//
// In the inertial frame the fluid turns rigidly about the fixed axis c at
// rate v0 / a; seen from the frame rotating at Omega about z, that axis
// turns backwards, c(t) = (c . b1(t), c . b2(t), c . b3). The topography
// hs = (Omega z)^2 / (2 g) cancels the centrifugal part of the balance, so
// the depth is h = (k1 - (v0 c(t) . n + Omega z)^2 / 2) / g.
#include "cases/case_options.hpp"
#include "cases/registry.hpp"
#include "cases/sphere_coordinates.hpp"

#include <cmath>

namespace sphsw {
namespace {

class UnsteadySolidBody final : public Case {
public:
  UnsteadySolidBody(const CatalogEntry& entry, double alpha)
      : Case(entry, {alpha, {}}), v0(parameter("v0")), k1(parameter("k1")), c_(tilted_axis(alpha)) {}

  Vec3 rotation_vector() const override { return {0, 0, earth::rotation_rate}; }

  double topography(const Vec3& X) const override {
    const double Wz = earth::rotation_rate * X.z();
    return Wz * Wz / (2 * earth::gravity);
  }
  double depth(const Vec3& X) const override { return exact_depth(0.0, X); }
  Vec3 velocity(const Vec3& X) const override { return exact_velocity(0.0, X); }

  bool has_exact_solution() const override { return true; }
  // g (h + hs) = -(1/2)(v0 c(t) . n + Omega z)^2 + (1/2)(Omega z)^2 + k1.
  double exact_depth(double t, const Vec3& X) const override {
    const Vec3 n = X / earth::radius;
    const double s = v0 * axis(t).dot(n) + earth::rotation_rate * X.z();
    return (k1 - 0.5 * s * s) / earth::gravity;
  }
  Vec3 exact_velocity(double t, const Vec3& X) const override {
    return v0 * axis(t).cross(X / earth::radius);
  }
  // Rigid rotation at rate v0 / a about c(t): zeta = 2 (v0 / a) c(t) . n.
  double exact_vorticity(double t, const Vec3& X) const override {
    return 2 * v0 / earth::radius * axis(t).dot(X / earth::radius);
  }

private:
  const double v0, k1; // 2 pi a / (12 days) [m/s]; [m^2/s^2]: the catalog's [parameters]

  // c(t): the inertial axis c in the basis b1(t), b2(t), b3 of the frame
  // rotating at Omega about z.
  Vec3 axis(double t) const {
    const double w = earth::rotation_rate * t;
    const Vec3 b1(std::cos(w), std::sin(w), 0.0), b2(-std::sin(w), std::cos(w), 0.0), b3(0, 0, 1);
    return {c_.dot(b1), c_.dot(b2), c_.dot(b3)};
  }

  Vec3 c_;
};

const bool registered = register_case("LSB", [](const CatalogEntry& entry, const CaseOptions& o) -> std::unique_ptr<Case> {
  reject_perturbed(o, entry);
  return std::make_unique<UnsteadySolidBody>(entry, checked_alpha(o, entry));
});

} // namespace
} // namespace sphsw
