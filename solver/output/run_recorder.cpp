#include "solver/output/run_recorder.hpp"

#include "solver/output/grid_interpolation.hpp"
#include "solver/output/reconstruction_check.hpp"
#include "solver/output/restart_file.hpp"
#include "solver/output/run_file_size.hpp"

#include <mpi.h>

#include <netcdf.h>

#include <algorithm>
#include <numeric>

namespace sphsw {

using format::nc_check;

RunRecorder::RunRecorder(const Simulation& sim)
    : grid_(format::LatLonGrid::one_degree(earth::radius)), topography_(sim.test_case().terms().topography) {
  if (topography_) {
    hs_grid_.resize(grid_.size());
    for (std::size_t a = 0; a < grid_.nlat(); ++a)
      for (std::size_t b = 0; b < grid_.nlon(); ++b)
        hs_grid_[grid_.index(a, b)] = sim.test_case().topography(grid_.position(a, b, earth::radius));
  }
}

void RunRecorder::record_output(const Simulation& sim) {
  // Every particle, gathered on the root rank in global-id order, so the
  // fields and the snapshot do not depend on the decomposition.
  record_snapshot(sim.snapshot(0), sim);
}

RunRecorder RunRecorder::up_to(const ParticleSnapshot& state, std::size_t diagnostics_rows,
                               const Simulation& sim) const {
  RunRecorder r = *this;
  if (r.diagnostics_.size() > diagnostics_rows) r.diagnostics_.resize(diagnostics_rows);
  // A state at an output time (a checkpoint taken there, a run that blew
  // up just after it) is that output: its level is replaced by the state,
  // which carries the restart quantities, rather than repeated, so that
  // every file's times increase strictly (a reader's time axis, `validate
  // score`, `--restart`). The replaced level is the same state, so the
  // same values.
  while (r.root_ && !r.times_.empty() && r.times_.back() >= state.time) r.drop_last_level();
  r.record_snapshot(state, sim);
  return r;
}

void RunRecorder::record_snapshot(ParticleSnapshot all, const Simulation& sim) {
  root_ = sim.rank() == 0;
  std::string problem;
  if (root_) {
    Particles p;
    p.resize(all.size());
    p.owned = all.size();
    p.id = all.id;
    p.x = all.x; p.y = all.y; p.z = all.z;
    p.u = all.u; p.v = all.v; p.w = all.w;
    p.m = all.m; p.h = all.h;
    const GridFields f = interpolate_to_grid(p, all.zeta, sim.kernel(), earth::radius, grid_,
                                             sim.settings().scheme.output, sim.smoothing_length(),
                                             all.volume.empty() ? nullptr : &all.volume);
    // The output checks its own reconstruction (reconstruction_check.hpp).
    if (const auto why = depth_reconstruction_problem(f.h, all.h, all.time)) {
      problem = *why;
    } else {
      if (all.zeta.empty()) sim_has_no_vorticity_ = true;
      times_.push_back(all.time);
      h_.insert(h_.end(), f.h.begin(), f.h.end());
      u_.insert(u_.end(), f.u.begin(), f.u.end());
      v_.insert(v_.end(), f.v.begin(), f.v.end());
      zeta_.insert(zeta_.end(), f.zeta.begin(), f.zeta.end());
      if (!snapshots_.empty()) {
        auto& previous = snapshots_.back();
        for (auto* a : {&previous.ax, &previous.ay, &previous.az, &previous.zeta, &previous.balsara,
                        &previous.velocity_gradient, &previous.volume})
          std::vector<double>().swap(*a);
      }
      snapshots_.push_back(std::move(all));
    }
  }
  // Every rank learns the root's verdict and stops with it (collective: the
  // callers record on every rank).
  int length = static_cast<int>(problem.size());
  MPI_Bcast(&length, 1, MPI_INT, 0, sim.communicator());
  problem.resize(static_cast<std::size_t>(length));
  MPI_Bcast(problem.data(), length, MPI_CHAR, 0, sim.communicator());
  if (!problem.empty()) throw RunUnreconstructable(problem);
}

void RunRecorder::drop_last_level() {
  const std::size_t cells = grid_.size();
  times_.pop_back();
  for (auto* field : {&h_, &u_, &v_, &zeta_}) field->resize(field->size() - std::min(cells, field->size()));
  snapshots_.pop_back();
}

void RunRecorder::record_diagnostics(const DiagnosticRecord& d) { diagnostics_.push_back(d); }

std::size_t RunRecorder::expected_bytes() const {
  RunFileShape shape;
  shape.particles = snapshots_.empty() ? 0 : snapshots_.front().id.size();
  shape.outputs = times_.size();
  shape.diagnostics_rows = diagnostics_.size();
  shape.vorticity = !sim_has_no_vorticity_;
  shape.topography = topography_;
  shape.restart_columns = 16;
  return static_cast<std::size_t>(estimated_run_file_bytes(shape));
}

void RunRecorder::write(const std::string& path, format::Attributes attributes, long steps) const {
  if (!root_) return; // the root rank holds the gathered outputs
  format::FieldFile file;
  file.expected_bytes = expected_bytes();
  file.grid = grid_;
  file.time_seconds = times_;
  auto add = [&](format::GridVariable var, const std::vector<double>& values) {
    var.values = values;
    file.variables.push_back(std::move(var));
  };
  add(format::depth_variable(), h_);
  add(format::zonal_wind_variable(), u_);
  add(format::meridional_wind_variable(), v_);
  // Advection-only runs compute no vorticity: no zeta variable, rather than NaN.
  if (!sim_has_no_vorticity_) add(format::vorticity_variable(), zeta_);
  if (topography_) add(format::topography_variable(), hs_grid_);
  file.attributes = std::move(attributes);
  file.add_groups = [this, steps](int ncid) {
    int gp, gd;
    nc_check(nc_def_grp(ncid, "particles", &gp), "particles group");
    const std::size_t n = snapshots_.empty() ? 0 : snapshots_.front().id.size();
    int dt, dn;
    nc_check(nc_def_dim(gp, "time", times_.size(), &dt), "particles time");
    nc_check(nc_def_dim(gp, "particle", n, &dn), "particle dimension");
    const std::string axes = "Earth-centred Cartesian components: x towards (0E, 0N), y towards (90E, 0N), "
                             "z towards the North Pole, in the rotating frame; u, v, w are the x, y, z components "
                             "of the velocity, not the eastward and northward winds of the root group";
    nc_check(nc_put_att_text(gp, NC_GLOBAL, "comment", axes.size(), axes.c_str()), "particles comment");
    const int vt = format::define_variable(gp, "time", NC_DOUBLE, {dt}, "s", "time since start");
    const int vid = format::define_variable(gp, "id", NC_INT64, {dt, dn}, "", "global particle id");
    struct Col { const char* name; const char* units; const char* long_name; std::vector<double> ParticleSnapshot::*field; };
    // Cartesian components (the solver's own variables), not the eastward
    // and northward winds u, v of the root group.
    const Col cols[] = {{"x", "m", "Cartesian position, x component", &ParticleSnapshot::x},
                        {"y", "m", "Cartesian position, y component", &ParticleSnapshot::y},
                        {"z", "m", "Cartesian position, z component", &ParticleSnapshot::z},
                        {"u", "m s-1", "Cartesian velocity, x component (not eastward)", &ParticleSnapshot::u},
                        {"v", "m s-1", "Cartesian velocity, y component (not northward)", &ParticleSnapshot::v},
                        {"w", "m s-1", "Cartesian velocity, z component", &ParticleSnapshot::w},
                        {"h", "m", "fluid depth", &ParticleSnapshot::h}, {"m", "m3", "fluid volume of the column (particle mass / density)", &ParticleSnapshot::m}};
    std::vector<int> ids;
    for (const auto& c : cols) ids.push_back(format::define_variable(gp, c.name, NC_DOUBLE, {dt, dn}, c.units, c.long_name));

    nc_check(nc_def_grp(ncid, "diagnostics", &gd), "diagnostics group");
    int ds;
    nc_check(nc_def_dim(gd, "step", diagnostics_.size(), &ds), "diagnostics dimension");
    const long long steps_ll = steps;
    nc_check(nc_put_att_longlong(gd, NC_GLOBAL, "steps", NC_INT64, 1, &steps_ll), "steps attribute");
    struct Diag { const char* name; const char* units; const char* long_name; double (*get)(const DiagnosticRecord&); };
    const Diag diags[] = {
        {"time", "s", "time since start", [](const DiagnosticRecord& d) { return d.time; }},
        {"mass", "m3", "total fluid volume sum_i m_i", [](const DiagnosticRecord& d) { return d.mass; }},
        {"energy", "m5 s-2", "total energy sum_i m_i (|u|^2/2 + g (h_i/2 + hs_i))", [](const DiagnosticRecord& d) { return d.energy; }},
        {"enstrophy", "m s-2", "potential enstrophy sum_i V_i (zeta_i + f_i)^2 / (2 h_i)", [](const DiagnosticRecord& d) { return d.enstrophy; }},
        {"angular_momentum_x", "m5 s-1", "sum_i m_i (X_i x u_i), x", [](const DiagnosticRecord& d) { return d.angular_momentum.x(); }},
        {"angular_momentum_y", "m5 s-1", "sum_i m_i (X_i x u_i), y", [](const DiagnosticRecord& d) { return d.angular_momentum.y(); }},
        {"angular_momentum_z", "m5 s-1", "sum_i m_i (X_i x u_i), z", [](const DiagnosticRecord& d) { return d.angular_momentum.z(); }},
        {"h_min", "m", "minimum particle depth", [](const DiagnosticRecord& d) { return d.h_min; }},
        {"h_max", "m", "maximum particle depth", [](const DiagnosticRecord& d) { return d.h_max; }},
        {"cfl_max", "1", "Courant number of the last step", [](const DiagnosticRecord& d) { return d.cfl_max; }},
        {"wall_seconds", "s", "wall-clock seconds since start", [](const DiagnosticRecord& d) { return d.wall_seconds; }},
        // The particle arrangement (runs with SPH forces only).
        {"kernel_sum_rms", "1", "rms over particles of sum_j V_j W_ij - 1", [](const DiagnosticRecord& d) { return d.kernel_sum_rms; }},
        {"kernel_sum_max", "1", "max over particles of |sum_j V_j W_ij - 1|", [](const DiagnosticRecord& d) { return d.kernel_sum_max; }},
        {"first_moment_rms", "1", "rms over particles of H |sum_j V_j grad_i W_ij|", [](const DiagnosticRecord& d) { return d.first_moment_rms; }},
        {"first_moment_max", "1", "max over particles of H |sum_j V_j grad_i W_ij|", [](const DiagnosticRecord& d) { return d.first_moment_max; }},
        {"spacing_min_over_mean", "1", "nearest-neighbour distance, minimum over particles, over the mean spacing", [](const DiagnosticRecord& d) { return d.spacing_min_over_mean; }},
    };
    const bool disorder = !diagnostics_.empty() && std::all_of(diagnostics_.begin(), diagnostics_.end(),
                                                                [](const DiagnosticRecord& d) { return d.has_disorder; });
    const std::size_t written = std::size(diags) - (disorder ? 0 : 5);
    std::vector<int> dids;
    for (std::size_t k = 0; k < written; ++k)
      dids.push_back(format::define_variable(gd, diags[k].name, NC_DOUBLE, {ds}, diags[k].units, diags[k].long_name));

    if (!times_.empty()) nc_check(nc_put_var_double(gp, vt, times_.data()), "writing particle times");
    for (std::size_t t = 0; t < snapshots_.size(); ++t) {
      const std::size_t start[2] = {t, 0}, count[2] = {1, n};
      const auto& s = snapshots_[t];
      std::vector<long long> id(s.id.begin(), s.id.end());
      nc_check(nc_put_vara_longlong(gp, vid, start, count, id.data()), "writing particle ids");
      for (std::size_t c = 0; c < std::size(cols); ++c)
        nc_check(nc_put_vara_double(gp, ids[c], start, count, (s.*(cols[c].field)).data()), "writing particles");
    }
    for (std::size_t k = 0; k < written; ++k) {
      std::vector<double> series;
      for (const auto& rec : diagnostics_) series.push_back(diags[k].get(rec));
      if (!series.empty()) nc_check(nc_put_var_double(gd, dids[k], series.data()), "writing diagnostics");
    }
    if (!snapshots_.empty()) write_restart_group(ncid, snapshots_.back());
  };
  format::write_field_file(path, file);
}

void RunRecorder::restore(const std::string& path, std::size_t outputs, int rank) {
  root_ = rank == 0;
  if (!root_) return;
  int ncid = -1;
  auto where = [&](const std::string& what) { return "cannot resume from '" + path + "': " + what; };
  try {
    nc_check(nc_open(path.c_str(), NC_NOWRITE, &ncid), "opening");
    auto var = [&](int g, const char* name, bool required) {
      int v = -1;
      if (nc_inq_varid(g, name, &v) != NC_NOERR && required) throw std::runtime_error(std::string("no variable ") + name);
      return v;
    };
    auto read = [&](int g, int v, std::size_t t0, std::size_t nt, std::size_t width) {
      std::vector<double> out(nt * width);
      const std::size_t start[3] = {t0, 0, 0}, count[3] = {nt, grid_.nlat(), grid_.nlon()};
      if (nt != 0 && width != 0) nc_check(nc_get_vara_double(g, v, start, count, out.data()), "reading");
      return out;
    };
    times_ = read(ncid, var(ncid, "time", true), 0, outputs, 1);
    for (auto [name, field] : {std::pair{"h", &h_}, {"u", &u_}, {"v", &v_}, {"zeta", &zeta_}}) {
      const int v = var(ncid, name, std::string(name) != "zeta");
      if (v < 0) { sim_has_no_vorticity_ = true; continue; }
      *field = read(ncid, v, 0, outputs, grid_.size());
    }
    int gp, gd, dim;
    std::size_t n = 0, rows = 0;
    nc_check(nc_inq_grp_ncid(ncid, "particles", &gp), "group particles");
    nc_check(nc_inq_dimid(gp, "particle", &dim), "particles/particle");
    nc_check(nc_inq_dimlen(gp, dim, &n), "particles/particle");
    snapshots_.clear();
    const char* names[] = {"x", "y", "z", "u", "v", "w", "h", "m"};
    std::vector<double> ParticleSnapshot::*fields[] = {&ParticleSnapshot::x, &ParticleSnapshot::y, &ParticleSnapshot::z,
                                                       &ParticleSnapshot::u, &ParticleSnapshot::v, &ParticleSnapshot::w,
                                                       &ParticleSnapshot::h, &ParticleSnapshot::m};
    for (std::size_t t = 0; t < outputs; ++t) {
      ParticleSnapshot s;
      s.time = times_[t];
      const std::size_t start[2] = {t, 0}, count[2] = {1, n};
      std::vector<long long> id(n);
      nc_check(nc_get_vara_longlong(gp, var(gp, "id", true), start, count, id.data()), "particles/id");
      s.id.assign(id.begin(), id.end());
      for (int k = 0; k < 8; ++k) {
        auto& column = s.*fields[k];
        column.resize(n);
        nc_check(nc_get_vara_double(gp, var(gp, names[k], true), start, count, column.data()), "particles");
      }
      snapshots_.push_back(std::move(s));
    }
    nc_check(nc_inq_grp_ncid(ncid, "diagnostics", &gd), "group diagnostics");
    nc_check(nc_inq_dimid(gd, "step", &dim), "diagnostics/step");
    nc_check(nc_inq_dimlen(gd, dim, &rows), "diagnostics/step");
    diagnostics_.assign(rows, DiagnosticRecord{});
    auto column = [&](const char* name) {
      std::vector<double> out(rows);
      if (rows) nc_check(nc_get_var_double(gd, var(gd, name, true), out.data()), std::string("diagnostics/") + name);
      return out;
    };
    const auto time = column("time"), mass = column("mass"), energy = column("energy"),
               enstrophy = column("enstrophy"), lx = column("angular_momentum_x"), ly = column("angular_momentum_y"),
               lz = column("angular_momentum_z"), hmin = column("h_min"), hmax = column("h_max"),
               cfl = column("cfl_max"), wall = column("wall_seconds");
    for (std::size_t k = 0; k < rows; ++k) {
      auto& d = diagnostics_[k];
      d.time = time[k]; d.mass = mass[k]; d.energy = energy[k]; d.enstrophy = enstrophy[k];
      d.angular_momentum = Vec3(lx[k], ly[k], lz[k]);
      d.h_min = hmin[k]; d.h_max = hmax[k]; d.cfl_max = cfl[k]; d.wall_seconds = wall[k];
    }
    // The disorder measures, when the checkpoint has them (runs with SPH forces).
    int probe = -1;
    if (rows && nc_inq_varid(gd, "kernel_sum_rms", &probe) == NC_NOERR) {
      const auto ks_rms = column("kernel_sum_rms"), ks_max = column("kernel_sum_max"),
                 fm_rms = column("first_moment_rms"), fm_max = column("first_moment_max"),
                 spacing = column("spacing_min_over_mean");
      for (std::size_t k = 0; k < rows; ++k) {
        auto& d = diagnostics_[k];
        d.has_disorder = true;
        d.kernel_sum_rms = ks_rms[k]; d.kernel_sum_max = ks_max[k];
        d.first_moment_rms = fm_rms[k]; d.first_moment_max = fm_max[k];
        d.spacing_min_over_mean = spacing[k];
      }
    }
    nc_close(ncid);
  } catch (const std::exception& e) {
    if (ncid >= 0) nc_close(ncid);
    throw std::runtime_error(where(e.what()));
  }
}

} // namespace sphsw
