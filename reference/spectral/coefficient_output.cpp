#include "reference/spectral/coefficient_output.hpp"

#include "solver/file_contract/field_file.hpp"

#include <netcdf.h>

#include <cmath>
#include <string>

namespace sphsw::spectral {

using format::put_text;

CoefficientRecorder::CoefficientRecorder(int truncation, double radius, double gravity)
    : truncation_(truncation), wind_truncation_(truncation + 1), radius_(radius), gravity_(gravity) {
  const auto n = static_cast<std::size_t>(truncation);
  const RingGrid grid = RingGrid::gaussian(n + 2, 2 * n + 4);
  synthesis_ = std::make_unique<HarmonicTransform>(truncation_, grid, radius);
  analysis_ = std::make_unique<HarmonicTransform>(wind_truncation_, grid, radius);
}

void CoefficientRecorder::record(double t, const ModelState& state, const Coefficients& surface_geopotential) {
  times_.push_back(t);
  Coefficients surface = state.geopotential;
  for (std::size_t i = 0; i < surface.size(); ++i) surface[i] = (surface[i] + surface_geopotential[i]) / gravity_;
  surface_.push_back(surface);
  vorticity_.push_back(state.vorticity);

  GridValues east, north;
  synthesis_->synthesise_wind(state.vorticity, state.divergence, east, north);
  const RingGrid& g = synthesis_->grid();
  GridValues wx(g.size()), wy(g.size()), wz(g.size());
  for (std::size_t j = 0; j < g.nrings(); ++j) {
    const double th = g.latitude[j];
    for (std::size_t i = 0; i < g.nlon; ++i) {
      const double la = g.longitude(i);
      const std::size_t k = g.index(j, i);
      wx[k] = -std::sin(la) * east[k] - std::sin(th) * std::cos(la) * north[k];
      wy[k] = std::cos(la) * east[k] - std::sin(th) * std::sin(la) * north[k];
      wz[k] = std::cos(th) * north[k];
    }
  }
  Coefficients cx, cy, cz;
  analysis_->analyse(wx, cx);
  analysis_->analyse(wy, cy);
  analysis_->analyse(wz, cz);
  wind_x_.push_back(cx);
  wind_y_.push_back(cy);
  wind_z_.push_back(cz);
}

namespace {

// (time, coefficient, part) doubles from complex coefficients, time-major.
std::vector<double> interleaved(const std::vector<Coefficients>& series) {
  std::vector<double> out;
  for (const auto& c : series)
    for (const auto& z : c) {
      out.push_back(z.real());
      out.push_back(z.imag());
    }
  return out;
}

} // namespace

void CoefficientRecorder::add_group(int ncid) const {
  using format::nc_check;
  int g = 0;
  nc_check(nc_def_grp(ncid, "coefficients", &g), "defining group coefficients");
  put_text(g, NC_GLOBAL, "convention",
           "libsharp's orthonormal spherical harmonics with the Condon-Shortley phase: a real field is "
           "f(lat, lon) = sum_l a_l0 Y_l0 + 2 Re sum_{m>0} sum_l a_lm Y_lm, Y_lm = P_lm(sin lat) exp(i m lon), "
           "the integral of |Y_lm|^2 over the unit sphere 1; lon in radians east of 0");
  put_text(g, NC_GLOBAL, "wind_axes",
           "wind_x, wind_y, wind_z: Cartesian components, x towards (lat 0, lon 0), y towards (lat 0, lon 90 E), "
           "z towards the north pole; east = -sin(lon) x + cos(lon) y, north = -sin(lat) cos(lon) x - sin(lat) "
           "sin(lon) y + cos(lat) z");
  put_text(g, NC_GLOBAL, "comment",
           "the model's state at each output time; surface_height and vorticity at the truncation T, the "
           "Cartesian wind at T + 1 (exact: the components of a wind of degree T are of degree T + 1)");
  const double T = truncation_.T(), T1 = wind_truncation_.T();
  nc_check(nc_put_att_double(g, NC_GLOBAL, "truncation", NC_DOUBLE, 1, &T), "attribute truncation");
  nc_check(nc_put_att_double(g, NC_GLOBAL, "truncation_wind", NC_DOUBLE, 1, &T1), "attribute truncation_wind");
  nc_check(nc_put_att_double(g, NC_GLOBAL, "radius", NC_DOUBLE, 1, &radius_), "attribute radius");
  int d_time, d_coef, d_wind, d_part;
  nc_check(nc_def_dim(g, "time", times_.size(), &d_time), "coefficients time dimension");
  nc_check(nc_def_dim(g, "coefficient", truncation_.size(), &d_coef), "coefficient dimension");
  nc_check(nc_def_dim(g, "coefficient_wind", wind_truncation_.size(), &d_wind), "coefficient_wind dimension");
  nc_check(nc_def_dim(g, "part", 2, &d_part), "part dimension");
  const int v_time = format::define_variable(g, "time", NC_DOUBLE, {d_time}, "s", "time since start");
  auto index_variables = [&](const Truncation& t, int dim, const std::string& suffix) {
    const int vl = format::define_variable(g, "degree" + suffix, NC_INT, {dim}, "1", "degree l");
    const int vm = format::define_variable(g, "order" + suffix, NC_INT, {dim}, "1", "order m (>= 0)");
    std::vector<int> l, m;
    for (int mm = 0; mm <= t.T(); ++mm)
      for (int ll = mm; ll <= t.T(); ++ll) {
        l.push_back(ll);
        m.push_back(mm);
      }
    return std::make_tuple(vl, vm, l, m);
  };
  auto [v_l, v_m, l, m] = index_variables(truncation_, d_coef, "");
  auto [v_lw, v_mw, lw, mw] = index_variables(wind_truncation_, d_wind, "_wind");
  struct Field {
    const char* name;
    const char* units;
    const char* long_name;
    const std::vector<Coefficients>* series;
    int dim;
  };
  const Field fields[] = {
      {"surface_height", "m", "free-surface height (Phi + Phi_s) / g", &surface_, d_coef},
      {"vorticity", "s-1", "relative vorticity", &vorticity_, d_coef},
      {"wind_x", "m s-1", "Cartesian wind component x", &wind_x_, d_wind},
      {"wind_y", "m s-1", "Cartesian wind component y", &wind_y_, d_wind},
      {"wind_z", "m s-1", "Cartesian wind component z", &wind_z_, d_wind},
  };
  std::vector<int> ids;
  for (const Field& f : fields) {
    const int id = format::define_variable(g, f.name, NC_DOUBLE, {d_time, f.dim, d_part}, f.units, f.long_name);
    put_text(g, id, "comment", "part 0 real, part 1 imaginary; coefficient k has degree(k), order(k)");
    ids.push_back(id);
  }
  nc_check(nc_put_var_double(g, v_time, times_.data()), "writing coefficients time");
  nc_check(nc_put_var_int(g, v_l, l.data()), "writing degree");
  nc_check(nc_put_var_int(g, v_m, m.data()), "writing order");
  nc_check(nc_put_var_int(g, v_lw, lw.data()), "writing degree_wind");
  nc_check(nc_put_var_int(g, v_mw, mw.data()), "writing order_wind");
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const std::vector<double> values = interleaved(*fields[k].series);
    if (!values.empty()) nc_check(nc_put_var_double(g, ids[k], values.data()), std::string("writing ") + fields[k].name);
  }
}

} // namespace sphsw::spectral
