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
#include <numbers>

namespace sphsw {
namespace {

class UnsteadySolidBody final : public Case {
public:
  explicit UnsteadySolidBody(double alpha) : alpha_(alpha), c_(tilted_axis(alpha)) {}

  std::string id() const override { return "LSB"; }
  std::string title() const override { return "Unsteady solid-body rotation with polar topography"; }
  std::string source() const override {
    return "Laeuter, Handorf & Dethloff 2005, J. Comput. Phys. 210, 535-553, sec. 4.2";
  }
  PhysicsTerms terms() const override { return {true, true, true}; }
  std::map<std::string, double> parameters() const override {
    return {{"alpha", alpha_}, {"v0", v0}, {"k1", k1}};
  }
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

  double default_days() const override { return 5; }
  std::vector<double> default_output_days() const override { return {1, 2, 3, 4, 5}; }

  static constexpr double v0 = 2 * std::numbers::pi * earth::radius / (12 * earth::day);
  static constexpr double k1 = 133681.0;

private:
  // c(t): the inertial axis c in the basis b1(t), b2(t), b3 of the frame
  // rotating at Omega about z.
  Vec3 axis(double t) const {
    const double w = earth::rotation_rate * t;
    const Vec3 b1(std::cos(w), std::sin(w), 0.0), b2(-std::sin(w), std::cos(w), 0.0), b3(0, 0, 1);
    return {c_.dot(b1), c_.dot(b2), c_.dot(b3)};
  }

  double alpha_;
  Vec3 c_;
};

const bool registered = register_case({"LSB", "Unsteady solid-body rotation with polar topography", "",
                                        [](const CaseOptions& o) -> std::unique_ptr<Case> {
                                          reject_perturbed(o, "LSB");
                                          return std::make_unique<UnsteadySolidBody>(
                                              checked_alpha(o, "LSB", std::numbers::pi / 4));
                                        }});

} // namespace
} // namespace sphsw
