// sphsw reference: the analytic reference field file of a case on the
// 1-degree grid, evaluated from the case's exact solution (no solver); with
// --points, the exact solution (and the topography) at any given points,
// written as a cell list (docs/user/file_contract.md, "Cell-list files"), so
// that a scorer evaluates the reference where another model's values are.
#include "solver/cli/commands.hpp"

#include "solver/file_contract/cell_list_file.hpp"
#include "solver/file_contract/field_file.hpp"
#include "solver/file_contract/output_days.hpp"
#include "solver/file_contract/provenance.hpp"
#include "solver/file_contract/run_attributes.hpp"
#include "cases/registry.hpp"
#include "solver/output/isolated_read.hpp"
#include "solver/run/run_request.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

namespace sphsw::cli {

namespace {

struct ReferenceOptions {
  std::string case_id, out, output_days, points;
  std::optional<double> alpha;
  bool perturbed = false;
  std::string variant;
};

// The days in order and without repeats (a repeated time made a file that
// validate score refuses), saying so on stderr when they were not.
void note_increasing(std::vector<double>& days) {
  if (const std::string note = format::make_output_days_increasing(days); !note.empty())
    std::cerr << "sphsw: note: " << note << "\n";
}

double radians(double deg) { return deg * 3.14159265358979323846 / 180.0; }

// The case's exact h, u, v, zeta at the output days and hs, at the points of
// a points file; a case without an exact solution gets hs alone (its
// reference is spectral, but a scorer needs the topography at its points).
int write_at_points(const Case& c, const ReferenceOptions& o, const format::Provenance& provenance) {
  // A corrupt points file fails with one line, not an abort inside libhdf5.
  probe_read_in_child(o.points, [&] { format::read_points(o.points); });
  const format::PointList points = format::read_points(o.points);
  const bool exact = c.has_exact_solution();
  if (!exact && !c.terms().topography)
    throw std::invalid_argument("case " + c.id() + " has no analytic solution and no topography: nothing to "
                                "evaluate at the points (its reference is spectral)");
  if (!exact && !o.output_days.empty())
    throw std::invalid_argument("case " + c.id() + " has no analytic solution: --points writes its hs only, "
                                "--output-days does not apply");
  std::vector<double> days;
  if (exact) {
    days = o.output_days.empty() ? c.default_output_days() : parse_number_list(o.output_days, "--output-days");
    for (double d : days)
      if (!(d >= 0)) throw std::invalid_argument("--output-days must be >= 0");
    note_increasing(days);
  }
  format::check_writable(o.out);

  format::CellListFile file;
  file.points = points;
  const std::size_t n = points.size();
  // Position and local unit vectors from the angles themselves, so that a
  // pole point has the east and north of its own meridian (the limit along
  // it, as a lat-lon model's pole row holds).
  std::vector<Vec3> X(n), east(n), north(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double th = radians(points.lat_deg[k]), la = radians(points.lon_deg[k]);
    X[k] = earth::radius * Vec3(std::cos(th) * std::cos(la), std::cos(th) * std::sin(la), std::sin(th));
    east[k] = Vec3(-std::sin(la), std::cos(la), 0.0);
    north[k] = Vec3(-std::sin(th) * std::cos(la), -std::sin(th) * std::sin(la), std::cos(th));
  }
  if (exact) {
    format::GridVariable h = format::depth_variable(), u = format::zonal_wind_variable(),
                         v = format::meridional_wind_variable(), zeta = format::vorticity_variable();
    bool have_zeta = true;
    for (double d : days) {
      const double t = d * earth::day;
      file.time_seconds.push_back(t);
      for (std::size_t k = 0; k < n; ++k) {
        const Vec3 U = c.exact_velocity(t, X[k]);
        h.values.push_back(c.exact_depth(t, X[k]));
        u.values.push_back(U.dot(east[k]));
        v.values.push_back(U.dot(north[k]));
        const double z = c.exact_vorticity(t, X[k]);
        have_zeta = have_zeta && std::isfinite(z);
        zeta.values.push_back(z);
      }
    }
    file.variables = {h, u, v};
    if (have_zeta) file.variables.push_back(zeta);
  }
  if (c.terms().topography) {
    format::GridVariable hs = format::topography_variable();
    hs.long_name += " (the case's formula at the point)";
    for (std::size_t k = 0; k < n; ++k) hs.values.push_back(c.topography(X[k]));
    file.variables.push_back(hs);
  }
  auto& at = file.attributes;
  format::add_identity(at, {std::string(exact ? "sphsw analytic reference at given points: "
                                              : "sphsw topography at given points: ") + c.title(),
                            c.source(), c.id(), c.parameters(), exact ? "analytic" : "topography", "exact"});
  at.text["dissipation"] = "none";
  at.text["points"] = format::portable_path(o.points); // no absolute path of the machine, as command_line
  if (c.options().variant) at.text["variant"] = *c.options().variant;
  provenance.add_to(at);
  format::write_cell_list_file(o.out, file);
  return 0;
}

int write_reference(const ReferenceOptions& o, int argc, const char* const* argv) {
  format::Provenance provenance(argc, argv, 1);
  CaseOptions co;
  co.alpha = o.alpha;
  if (o.perturbed) co.perturbed = true;
  if (!o.variant.empty()) co.variant = o.variant;
  const auto c = make_case(o.case_id, co);
  if (!o.points.empty()) return write_at_points(*c, o, provenance);
  if (!c->has_exact_solution())
    throw std::invalid_argument("case " + c->id() + " has no analytic solution (its reference is spectral)");
  std::vector<double> days = o.output_days.empty() ? c->default_output_days()
                                                   : parse_number_list(o.output_days, "--output-days");
  for (double d : days)
    if (!(d >= 0)) throw std::invalid_argument("--output-days must be >= 0");
  note_increasing(days);
  format::check_writable(o.out);

  format::FieldFile file;
  file.grid = format::LatLonGrid::one_degree(earth::radius);
  const auto& g = file.grid;
  format::GridVariable h = format::depth_variable(), u = format::zonal_wind_variable(),
                       v = format::meridional_wind_variable(), zeta = format::vorticity_variable(),
                       hs = format::topography_variable();
  bool have_zeta = true;
  for (double d : days) {
    const double t = d * earth::day;
    file.time_seconds.push_back(t);
    for (std::size_t a = 0; a < g.nlat(); ++a)
      for (std::size_t b = 0; b < g.nlon(); ++b) {
        const Vec3 X = g.position(a, b, earth::radius);
        const Vec3 U = c->exact_velocity(t, X);
        h.values.push_back(c->exact_depth(t, X));
        u.values.push_back(U.dot(g.east(a, b)));
        v.values.push_back(U.dot(g.north(a, b)));
        const double z = c->exact_vorticity(t, X);
        have_zeta = have_zeta && std::isfinite(z);
        zeta.values.push_back(z);
      }
  }
  file.variables = {h, u, v};
  if (have_zeta) file.variables.push_back(zeta);
  if (c->terms().topography) {
    for (std::size_t a = 0; a < g.nlat(); ++a)
      for (std::size_t b = 0; b < g.nlon(); ++b) hs.values.push_back(c->topography(g.position(a, b, earth::radius)));
    file.variables.push_back(hs);
  }
  auto& at = file.attributes;
  format::add_identity(at, {"sphsw analytic reference: " + c->title(), c->source(), c->id(), c->parameters(),
                            "analytic", "exact"});
  at.text["dissipation"] = "none";
  if (c->options().variant) at.text["variant"] = *c->options().variant;
  provenance.add_to(at);
  format::write_field_file(o.out, file);
  return 0;
}

} // namespace

Command add_reference_command(CLI::App& app, int argc, const char* const* argv) {
  auto o = std::make_shared<ReferenceOptions>();
  auto* sub = app.add_subcommand("reference", "Write a case's analytic reference field file on the 1-degree grid, "
                                              "or (--points) its exact solution and topography at given points.");
  sub->add_option("--case", o->case_id, "Case id of a case with an exact solution (reference kind analytic in the "
                                        "catalog); with --points also a case with topography (hs only)")->required();
  sub->add_option("--alpha", o->alpha, "Rotation angle alpha [rad]");
  sub->add_flag("--perturbed", o->perturbed, "Perturbed variant (GAL)");
  sub->add_option("--variant", o->variant, "Catalog variant by name, as sphsw run --variant");
  sub->add_option("--output-days", o->output_days, "Comma-separated days (default: the case's output days)");
  sub->add_option("--points", o->points,
                  "netCDF file with variables lat and lon [degrees] (any shape, the same count): evaluate h, u, "
                  "v, zeta and hs there instead, written as a cell list (dimension cell)");
  sub->add_option("--out,-o", o->out, "Output field file (written atomically)")->required();
  return [o, argc, argv] { return write_reference(*o, argc, argv); };
}

} // namespace sphsw::cli
