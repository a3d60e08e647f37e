// W2: global steady state nonlinear zonal geostrophic flow
// (Williamson et al. 1992, section 3, case 2).
#include "cases/case_options.hpp"
#include "cases/registry.hpp"
#include "cases/sphere_coordinates.hpp"

#include <numbers>

namespace sphsw {
namespace {

class SteadyZonalFlow final : public Case {
public:
  explicit SteadyZonalFlow(double alpha) : alpha_(alpha), k_(tilted_axis(alpha)) {}

  std::string id() const override { return "W2"; }
  std::string title() const override { return "Global steady state nonlinear zonal geostrophic flow"; }
  std::string source() const override { return "Williamson et al. 1992, J. Comput. Phys. 102, sec. 3 case 2"; }
  PhysicsTerms terms() const override { return {true, true, false}; }
  std::map<std::string, double> parameters() const override {
    return {{"alpha", alpha_}, {"u0", u0}, {"gh0", gh0}};
  }
  // The rotation axis tilts with the flow so that the state is steady.
  Vec3 rotation_vector() const override { return earth::rotation_rate * k_; }

  double depth(const Vec3& X) const override {
    const double s = k_.dot(X) / earth::radius;
    return (gh0 - (earth::radius * earth::rotation_rate * u0 + 0.5 * u0 * u0) * s * s) / earth::gravity;
  }
  Vec3 velocity(const Vec3& X) const override { return (u0 / earth::radius) * k_.cross(X); }

  bool has_exact_solution() const override { return true; }
  double exact_depth(double, const Vec3& X) const override { return depth(X); }
  Vec3 exact_velocity(double, const Vec3& X) const override { return velocity(X); }
  // Solid-body rotation at rate u0/a about k: zeta = 2 (u0/a) k . X/a.
  double exact_vorticity(double, const Vec3& X) const override {
    return 2.0 * u0 / earth::radius * k_.dot(X) / earth::radius;
  }

  double default_days() const override { return 5; }
  std::vector<double> default_output_days() const override { return {1, 2, 3, 4, 5}; }

  static constexpr double u0 = 2 * std::numbers::pi * earth::radius / (12 * earth::day);
  static constexpr double gh0 = 2.94e4;

private:
  double alpha_;
  Vec3 k_;
};

const bool registered = register_case({"W2", "Global steady state nonlinear zonal geostrophic flow", "",
                                        [](const CaseOptions& o) -> std::unique_ptr<Case> {
                                          reject_perturbed(o, "W2");
                                          return std::make_unique<SteadyZonalFlow>(checked_alpha(o, "W2", 0.0));
                                        }});

} // namespace
} // namespace sphsw
