// W2: global steady state nonlinear zonal geostrophic flow
// (Williamson et al. 1992, section 3, case 2).
#include "cases/case_options.hpp"
#include "cases/registry.hpp"
#include "cases/sphere_coordinates.hpp"


namespace sphsw {
namespace {

class SteadyZonalFlow final : public Case {
public:
  SteadyZonalFlow(const CatalogEntry& entry, double alpha)
      : Case(entry, {alpha, {}}), u0(parameter("u0")), gh0(parameter("gh0")), k_(tilted_axis(alpha)) {}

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

private:
  const double u0, gh0; // 2 pi a / (12 days); g h0 [m^2/s^2]
  Vec3 k_;
};

const bool registered = register_case("W2", [](const CatalogEntry& entry, const CaseOptions& o) -> std::unique_ptr<Case> {
  reject_perturbed(o, entry);
  return std::make_unique<SteadyZonalFlow>(entry, checked_alpha(o, entry));
});

} // namespace
} // namespace sphsw
