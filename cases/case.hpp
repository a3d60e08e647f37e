// A test case: its catalog entry (data, cases/<id>.toml) plus the small
// functions of its fields (one C++ file per case, cases/<id>_<name>.cpp).
//
// Every part of sphsw that needs a case (the SPH solver, the spectral
// reference model, the analytic reference writer) reads it through this
// interface, so each case is defined exactly once: what is data (id, title,
// source, physics terms, parameters, run length, output days) comes from
// the catalog entry, what is a formula from the C++ file, which reads its
// constants from the entry's parameters. A case registers itself by id
// (registry.hpp); nothing else in the project names it.
#pragma once

#include "cases/catalog.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

namespace sphsw {

using Vec3 = Eigen::Vector3d;

// Physical constants shared by all cases (Williamson et al. 1992, table 1;
// docs/user/cases.md).
namespace earth {
inline constexpr double radius = 6.37122e6;       // a [m]
inline constexpr double rotation_rate = 7.292e-5; // Omega [1/s]
inline constexpr double gravity = 9.80616;        // g [m/s^2]
inline constexpr double day = 86400.0;            // [s]
} // namespace earth

class Case {
public:
  virtual ~Case() = default;

  // From the catalog entry.
  const CatalogEntry& catalog() const { return entry_; }
  const std::string& id() const { return entry_.id; }        // upper case: "W2"
  const std::string& title() const { return entry_.title; }
  const std::string& source() const { return entry_.source; } // paper and section
  const PhysicsTerms& terms() const { return entry_.terms; }
  // The options the case was made with, defaults filled in (alpha of W1,
  // W2, W3, LSB; perturbed of GAL).
  const CaseOptions& options() const { return options_; }
  // make_case records the variant named with --variant (the factories make
  // cases from alpha and perturbed only).
  void name_variant(const std::string& name) { options_.variant = name; }

  // The parameters written as attributes (docs/user/file_contract.md): the
  // catalog's [parameters], the options (alpha, perturbed as 0/1) and what
  // the case derives from them (derived_parameters, e.g. GAL's h0).
  std::map<std::string, double> parameters() const;

  // Run length and output days of the catalog variant these options are,
  // else the case's [run].
  double default_days() const;
  std::vector<double> default_output_days() const;

  // "W2 alpha=0.05" style label for listings and run folders.
  std::string label() const;

  // Rotation vector Omega_vec [1/s] (W2 and W3 tilt it with alpha).
  virtual Vec3 rotation_vector() const = 0;

  // Initial state at a point X on the sphere of radius earth::radius.
  virtual double depth(const Vec3& X) const = 0;     // h [m]
  virtual Vec3 velocity(const Vec3& X) const = 0;    // tangent 3-vector [m/s]
  virtual double topography(const Vec3& /*X*/) const { return 0.0; } // hs [m]

  // Prescribed wind for advection-only cases (terms().momentum == false).
  virtual Vec3 prescribed_velocity(double /*t*/, const Vec3& X) const { return velocity(X); }

  // Source terms of a forced case (terms().forcing; W4): F, tangent to the
  // sphere [m/s^2], added to Du/Dt, and S [m/s] added to Dh/Dt, at the point
  // X and time t (docs/design/method.md, "Forcing"). Called only when
  // terms().forcing is set.
  virtual Vec3 momentum_forcing(double /*t*/, const Vec3& /*X*/) const { return Vec3::Zero(); }
  virtual double depth_forcing(double /*t*/, const Vec3& /*X*/) const { return 0.0; }
  // Both sources at one (t, X), the same numbers as the two calls above. The
  // solver asks for both at every particle once a step; a case whose two
  // share their costly parts overrides it (W4: its low and jet were 18 % of
  // a W4 run at N = 40962 when each source evaluated them apart).
  struct Forcing {
    Vec3 momentum = Vec3::Zero();
    double depth = 0.0;
  };
  virtual Forcing forcing(double t, const Vec3& X) const { return {momentum_forcing(t, X), depth_forcing(t, X)}; }

  // Exact solution, where one is known.
  virtual bool has_exact_solution() const { return false; }
  virtual double exact_depth(double /*t*/, const Vec3& X) const { return depth(X); }
  virtual Vec3 exact_velocity(double /*t*/, const Vec3& X) const { return velocity(X); }
  // Relative vorticity of the exact solution; NaN where not provided.
  virtual double exact_vorticity(double t, const Vec3& X) const;

protected:
  Case(CatalogEntry entry, CaseOptions resolved);

  // A number of the catalog's [parameters]; throws std::runtime_error naming
  // the catalog file if it is missing.
  double parameter(const std::string& name) const;
  // Parameters computed from the catalog's (written with them).
  virtual std::map<std::string, double> derived_parameters() const { return {}; }

private:
  CatalogEntry entry_;
  CaseOptions options_;
};

} // namespace sphsw
