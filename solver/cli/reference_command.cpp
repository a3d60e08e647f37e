// sphsw reference: the analytic reference field file of a case on the
// 1-degree grid, evaluated from the case's exact solution (no solver).
#include "solver/cli/commands.hpp"

#include "solver/file_contract/field_file.hpp"
#include "solver/file_contract/provenance.hpp"
#include "solver/file_contract/run_attributes.hpp"
#include "cases/registry.hpp"
#include "solver/run/run_request.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

namespace sphsw::cli {

namespace {

struct ReferenceOptions {
  std::string case_id, out, output_days;
  std::optional<double> alpha;
  bool perturbed = false;
  std::string variant;
};

int write_reference(const ReferenceOptions& o, int argc, const char* const* argv) {
  format::Provenance provenance(argc, argv, 1);
  CaseOptions co;
  co.alpha = o.alpha;
  if (o.perturbed) co.perturbed = true;
  if (!o.variant.empty()) co.variant = o.variant;
  const auto c = make_case(o.case_id, co);
  if (!c->has_exact_solution())
    throw std::invalid_argument("case " + c->id() + " has no analytic solution (its reference is spectral)");
  std::vector<double> days = o.output_days.empty() ? c->default_output_days()
                                                   : parse_number_list(o.output_days, "--output-days");
  for (double d : days)
    if (!(d >= 0)) throw std::invalid_argument("--output-days must be >= 0");
  std::sort(days.begin(), days.end());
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
  auto* sub = app.add_subcommand("reference", "Write a case's analytic reference field file on the 1-degree grid.");
  sub->add_option("--case", o->case_id, "Case id of a case with an exact solution (reference kind analytic in the catalog)")->required();
  sub->add_option("--alpha", o->alpha, "Rotation angle alpha [rad]");
  sub->add_flag("--perturbed", o->perturbed, "Perturbed variant (GAL)");
  sub->add_option("--variant", o->variant, "Catalog variant by name, as sphsw run --variant");
  sub->add_option("--output-days", o->output_days, "Comma-separated days (default: the case's output days)");
  sub->add_option("--out,-o", o->out, "Output field file (written atomically)")->required();
  return [o, argc, argv] { return write_reference(*o, argc, argv); };
}

} // namespace sphsw::cli
