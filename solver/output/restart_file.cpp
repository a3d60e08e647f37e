#include "solver/output/restart_file.hpp"

#include <netcdf.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace sphsw {

using format::nc_check;

void write_restart_group(int ncid, const ParticleSnapshot& s) {
  int g, dn, d9 = -1;
  nc_check(nc_def_grp(ncid, "restart", &g), "restart group");
  nc_check(nc_def_dim(g, "particle", s.size(), &dn), "restart particle dimension");
  const double time = s.time, cfl = s.last_cfl;
  const long long steps = s.steps;
  nc_check(nc_put_att_double(g, NC_GLOBAL, "time", NC_DOUBLE, 1, &time), "restart time");
  nc_check(nc_put_att_longlong(g, NC_GLOBAL, "steps", NC_INT64, 1, &steps), "restart steps");
  nc_check(nc_put_att_double(g, NC_GLOBAL, "last_cfl", NC_DOUBLE, 1, &cfl), "restart last_cfl");
  const std::string note = "State at the last time of group particles that a bitwise restart needs "
                           "besides it (sphsw run --restart)";
  nc_check(nc_put_att_text(g, NC_GLOBAL, "comment", note.size(), note.c_str()), "restart comment");
  struct Column { const char* name; const char* units; const char* long_name; const std::vector<double>* values; };
  const Column columns[] = {
      {"ax", "m s-2", "tangent acceleration of the last force evaluation, x", &s.ax},
      {"ay", "m s-2", "tangent acceleration of the last force evaluation, y", &s.ay},
      {"az", "m s-2", "tangent acceleration of the last force evaluation, z", &s.az},
      {"zeta", "s-1", "SPH relative vorticity", &s.zeta},
      {"balsara", "1", "Balsara factor of the viscosity switch (lagged input)", &s.balsara},
      {"volume", "m2", "particle area of an advection-only run", &s.volume}};
  std::vector<std::pair<int, const std::vector<double>*>> vars;
  const int vid = format::define_variable(g, "id", NC_INT64, {dn}, "", "global particle id");
  for (const auto& c : columns)
    if (c.values->size() == s.size() && !c.values->empty())
      vars.emplace_back(format::define_variable(g, c.name, NC_DOUBLE, {dn}, c.units, c.long_name), c.values);
  int vg = -1;
  if (!s.velocity_gradient.empty()) {
    nc_check(nc_def_dim(g, "component", 9, &d9), "restart component dimension");
    vg = format::define_variable(g, "velocity_gradient", NC_DOUBLE, {dn, d9}, "s-1",
                                 "SPH velocity gradient G(b, c) = d u_c / d x_b at 3 b + c (lagged input of the "
                                 "viscosity switch)");
  }
  std::vector<long long> id(s.id.begin(), s.id.end());
  nc_check(nc_put_var_longlong(g, vid, id.data()), "writing restart ids");
  for (const auto& [v, values] : vars) nc_check(nc_put_var_double(g, v, values->data()), "writing restart group");
  if (vg >= 0) nc_check(nc_put_var_double(g, vg, s.velocity_gradient.data()), "writing restart gradients");
}

namespace {

struct File {
  int id = -1;
  ~File() { if (id >= 0) nc_close(id); }
};

format::Attributes read_attributes(int ncid) {
  format::Attributes a;
  int natts = 0;
  nc_check(nc_inq_natts(ncid, &natts), "attributes");
  for (int k = 0; k < natts; ++k) {
    char name[NC_MAX_NAME + 1];
    nc_check(nc_inq_attname(ncid, NC_GLOBAL, k, name), "attribute name");
    nc_type type;
    std::size_t len;
    nc_check(nc_inq_att(ncid, NC_GLOBAL, name, &type, &len), "attribute");
    if (type == NC_CHAR) {
      std::string text(len, '\0');
      nc_check(nc_get_att_text(ncid, NC_GLOBAL, name, text.data()), "attribute text");
      a.text[name] = text;
    } else if (len == 1 && type != NC_STRING) {
      double value;
      nc_check(nc_get_att_double(ncid, NC_GLOBAL, name, &value), "attribute value");
      a.numbers[name] = value;
    }
  }
  return a;
}

// Reads variable 'name' of group g at the time level 'level' (or whole, when
// level < 0); empty if the variable is absent and not required.
std::vector<double> read_column(int g, const char* name, long level, std::size_t n, std::size_t width,
                                bool required, const std::string& where) {
  int v;
  if (nc_inq_varid(g, name, &v) != NC_NOERR) {
    if (required) throw std::runtime_error(where + " has no variable '" + name + "'");
    return {};
  }
  std::vector<double> out(n * width);
  if (level >= 0) {
    const std::size_t start[2] = {static_cast<std::size_t>(level), 0}, count[2] = {1, n};
    nc_check(nc_get_vara_double(g, v, start, count, out.data()), where + "/" + name);
  } else {
    nc_check(nc_get_var_double(g, v, out.data()), where + "/" + name);
  }
  return out;
}

} // namespace

RestartFile read_restart(const std::string& path) {
  RestartFile r;
  File f;
  try {
    nc_check(nc_open(path.c_str(), NC_NOWRITE, &f.id), "opening");
    r.attributes = read_attributes(f.id);
    int gp, gr;
    if (nc_inq_grp_ncid(f.id, "particles", &gp) != NC_NOERR) throw std::runtime_error("no group 'particles'");
    if (nc_inq_grp_ncid(f.id, "restart", &gr) != NC_NOERR)
      throw std::runtime_error("no group 'restart' (a run file of an sphsw before restarts, or not a run file)");
    int dt, dn;
    std::size_t times, n, nr;
    nc_check(nc_inq_dimid(gp, "time", &dt), "particles/time");
    nc_check(nc_inq_dimid(gp, "particle", &dn), "particles/particle");
    nc_check(nc_inq_dimlen(gp, dt, &times), "particles/time");
    nc_check(nc_inq_dimlen(gp, dn, &n), "particles/particle");
    nc_check(nc_inq_dimid(gr, "particle", &dn), "restart/particle");
    nc_check(nc_inq_dimlen(gr, dn, &nr), "restart/particle");
    if (times == 0 || n == 0) throw std::runtime_error("the particles group is empty");
    if (nr != n) throw std::runtime_error("groups 'particles' and 'restart' differ in particle count");
    const long last = static_cast<long>(times) - 1;
    auto& s = r.state;
    std::vector<double> t = read_column(gp, "time", -1, times, 1, true, "particles");
    s.time = t.back();
    double restart_time = 0, cfl = 0;
    long long steps = 0;
    nc_check(nc_get_att_double(gr, NC_GLOBAL, "time", &restart_time), "restart/time");
    nc_check(nc_get_att_longlong(gr, NC_GLOBAL, "steps", &steps), "restart/steps");
    nc_check(nc_get_att_double(gr, NC_GLOBAL, "last_cfl", &cfl), "restart/last_cfl");
    if (restart_time != s.time) throw std::runtime_error("the restart group is not of the last particle time");
    s.steps = static_cast<long>(steps);
    s.last_cfl = cfl;
    int vid;
    std::vector<long long> ids(n), rids(n);
    nc_check(nc_inq_varid(gp, "id", &vid), "particles/id");
    const std::size_t start[2] = {static_cast<std::size_t>(last), 0}, count[2] = {1, n};
    nc_check(nc_get_vara_longlong(gp, vid, start, count, ids.data()), "particles/id");
    nc_check(nc_inq_varid(gr, "id", &vid), "restart/id");
    nc_check(nc_get_var_longlong(gr, vid, rids.data()), "restart/id");
    if (ids != rids) throw std::runtime_error("groups 'particles' and 'restart' differ in their particle ids");
    s.id.assign(ids.begin(), ids.end());
    std::vector<double>* columns[] = {&s.x, &s.y, &s.z, &s.u, &s.v, &s.w, &s.h, &s.m};
    const char* names[] = {"x", "y", "z", "u", "v", "w", "h", "m"};
    for (int k = 0; k < 8; ++k) *columns[k] = read_column(gp, names[k], last, n, 1, true, "particles");
    s.ax = read_column(gr, "ax", -1, n, 1, false, "restart");
    s.ay = read_column(gr, "ay", -1, n, 1, false, "restart");
    s.az = read_column(gr, "az", -1, n, 1, false, "restart");
    s.zeta = read_column(gr, "zeta", -1, n, 1, false, "restart");
    s.balsara = read_column(gr, "balsara", -1, n, 1, false, "restart");
    s.volume = read_column(gr, "volume", -1, n, 1, false, "restart");
    s.velocity_gradient = read_column(gr, "velocity_gradient", -1, n, 9, false, "restart");
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot restart from '" + path + "': " + e.what());
  }
  return r;
}

void check_restart_state(const ParticleSnapshot& s, double radius, bool momentum, const std::string& path) {
  const std::size_t n = s.size();
  auto bad = [&](std::size_t i, const char* quantity, double value, const char* rule) {
    char line[512];
    std::snprintf(line, sizeof line, "cannot restart from '%s': particle %lld has %s = %.17g (%s)", path.c_str(),
                  static_cast<long long>(s.id[i]), quantity, value, rule);
    return std::invalid_argument(line);
  };
  std::vector<char> seen(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto id = s.id[i];
    if (id < 0 || static_cast<std::size_t>(id) >= n || seen[static_cast<std::size_t>(id)])
      throw std::invalid_argument("cannot restart from '" + path + "': particle ids are not 0.." +
                                  std::to_string(n - 1) + " once each (id " + std::to_string(id) + ")");
    seen[static_cast<std::size_t>(id)] = 1;
  }
  auto each = [&](const std::vector<double>& a, const char* name) {
    for (std::size_t i = 0; i < a.size() && i < n; ++i)
      if (!std::isfinite(a[i])) throw bad(i, name, a[i], "must be finite");
  };
  each(s.x, "position x"); each(s.y, "position y"); each(s.z, "position z");
  each(s.u, "velocity u"); each(s.v, "velocity v"); each(s.w, "velocity w");
  each(s.h, "depth h"); each(s.m, "mass m");
  each(s.ax, "acceleration ax"); each(s.ay, "acceleration ay"); each(s.az, "acceleration az");
  each(s.zeta, "vorticity zeta"); each(s.balsara, "Balsara factor"); each(s.velocity_gradient, "velocity gradient");
  each(s.volume, "volume");
  for (std::size_t i = 0; i < n; ++i) {
    // The drift keeps |X| = a to round-off (geodesic motion, renormalised
    // each step): 1e-9 relative (6 mm on the Earth) is far above round-off
    // over any run and far below any real displacement.
    const double r = std::sqrt(s.x[i] * s.x[i] + s.y[i] * s.y[i] + s.z[i] * s.z[i]);
    if (!(std::abs(r / radius - 1) <= 1e-9)) throw bad(i, "|X| - a [m]", r - radius, "must be 0: on the sphere");
    // The velocity is tangent: the kicks are tangent and the drift carries
    // it by parallel transport, so its radial part u . X / |X| is round-off
    // of its components (measured at most 2.2e-16 |u| in the run
    // files of every case, N = 642). The run would drop a radial part (every step
    // projects onto the tangent plane), so one beyond 1e-9 |u| (the
    // position's tolerance) is refused rather than lost. The floor of
    // 1e-12 m/s is round-off of a particle at rest.
    const double speed = std::sqrt(s.u[i] * s.u[i] + s.v[i] * s.v[i] + s.w[i] * s.w[i]);
    const double radial = (s.u[i] * s.x[i] + s.v[i] * s.y[i] + s.w[i] * s.z[i]) / r;
    if (!(std::abs(radial) <= 1e-9 * speed + 1e-12))
      throw bad(i, "radial velocity u . X / |X| [m/s]", radial, "must be 0: the velocity is tangent to the sphere");
    if (momentum) {
      if (!(s.m[i] > 0)) throw bad(i, "mass m", s.m[i], "must be > 0");
      if (!(s.h[i] > 0)) throw bad(i, "depth h", s.h[i], "must be > 0");
    } else {
      if (!(s.m[i] >= 0)) throw bad(i, "mass m", s.m[i], "must be >= 0: the tracer's V h");
      if (i < s.volume.size() && !(s.volume[i] > 0)) throw bad(i, "volume", s.volume[i], "must be > 0");
    }
  }
}

} // namespace sphsw
