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
  explicit CosineBell(double alpha)
      : alpha_(alpha), k_(tilted_axis(alpha)), centre_(point_on_sphere(lon_c, lat_c, 1.0)) {}

  std::string id() const override { return "W1"; }
  std::string title() const override { return "Advection of a cosine bell over the pole"; }
  std::string source() const override { return "Williamson et al. 1992, J. Comput. Phys. 102, sec. 3 case 1"; }
  PhysicsTerms terms() const override { return {false, false, false}; }
  std::map<std::string, double> parameters() const override {
    return {{"alpha", alpha_}, {"u0", u0}, {"h0", h0}, {"R", R}, {"lon_c", lon_c}, {"lat_c", lat_c}};
  }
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

  double default_days() const override { return 12; }
  std::vector<double> default_output_days() const override { return {3, 6, 9, 12}; }

  static constexpr double u0 = 2 * pi * earth::radius / (12 * earth::day);
  static constexpr double h0 = 1000.0, R = earth::radius / 3, lon_c = 1.5 * pi, lat_c = 0.0;

private:
  // h = (h0/2)(1 + cos(pi r / R)) for great-circle distance r < R, else 0.
  double bell(const Vec3& n) const {
    const double r = earth::radius * std::atan2(n.cross(centre_).norm(), n.dot(centre_));
    return r < R ? 0.5 * h0 * (1 + std::cos(pi * r / R)) : 0.0;
  }

  double alpha_;
  Vec3 k_, centre_;
};

const bool registered = register_case({"W1", "Advection of a cosine bell over the pole", "",
                                        [](const CaseOptions& o) -> std::unique_ptr<Case> {
                                          reject_perturbed(o, "W1");
                                          return std::make_unique<CosineBell>(checked_alpha(o, "W1", 0.0));
                                        }});

} // namespace
} // namespace sphsw
