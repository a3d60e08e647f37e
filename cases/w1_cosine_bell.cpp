// W1: advection of a cosine bell by the solid-body wind
// (Williamson et al. 1992, section 3, case 1).
//
// Advection only (terms().momentum == false): the wind is prescribed, the
// tracer h is carried by the particles, and no SPH forces are computed. The
// exact solution is the initial bell turned rigidly about k(alpha) by the
// angle (u0 / a) t: one revolution in 12 days.
#include "cases/case_options.hpp"
#include "cases/registry.hpp"
#include "cases/sphere_coordinates.hpp"

#include <cmath>
#include <numbers>

namespace sphsw {
namespace {

constexpr double pi = std::numbers::pi;

class CosineBell final : public Case {
public:
  CosineBell(const CatalogEntry& entry, double alpha)
      : Case(entry, {alpha, {}}), u0(parameter("u0")), h0(parameter("h0")), R(parameter("R")),
        k_(tilted_axis(alpha)), centre_(point_on_sphere(parameter("lon_c"), parameter("lat_c"), 1.0)) {}

  // Not used by the advection (no Coriolis term); the Earth's, for diagnostics.
  Vec3 rotation_vector() const override { return {0, 0, earth::rotation_rate}; }

  double depth(const Vec3& X) const override { return bell(X / X.norm()); }
  Vec3 velocity(const Vec3& X) const override { return (u0 / earth::radius) * k_.cross(X); }
  Vec3 prescribed_velocity(double, const Vec3& X) const override { return velocity(X); }

  bool has_exact_solution() const override { return true; }
  // The point that sits at X at time t was at R(-w t) X at time 0.
  double exact_depth(double t, const Vec3& X) const override {
    const Eigen::AngleAxisd back(-(u0 / earth::radius) * t, k_);
    return bell(back * (X / X.norm()));
  }
  Vec3 exact_velocity(double, const Vec3& X) const override { return velocity(X); }
  // The wind's vorticity: rigid rotation at rate u0/a about k, 2 (u0/a) k . n.
  double exact_vorticity(double, const Vec3& X) const override {
    return 2.0 * u0 / earth::radius * k_.dot(X / X.norm());
  }

private:
  // u0 = 2 pi a / (12 days), bell height h0 and radius R = a / 3, centre
  // (lon_c, lat_c) = (3 pi / 2, 0): the catalog's [parameters].
  const double u0, h0, R;

  // h = (h0/2)(1 + cos(pi r / R)) for great-circle distance r < R, else 0.
  double bell(const Vec3& n) const {
    const double r = earth::radius * std::atan2(n.cross(centre_).norm(), n.dot(centre_));
    return r < R ? 0.5 * h0 * (1 + std::cos(pi * r / R)) : 0.0;
  }

  Vec3 k_, centre_;
};

const bool registered = register_case("W1", [](const CatalogEntry& entry, const CaseOptions& o) -> std::unique_ptr<Case> {
  reject_perturbed(o, entry);
  return std::make_unique<CosineBell>(entry, checked_alpha(o, entry));
});

} // namespace
} // namespace sphsw
