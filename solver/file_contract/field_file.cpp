#include "solver/file_contract/field_file.hpp"

#include <netcdf.h>
#include <netcdf_mem.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace sphsw::format {

void nc_check(int status, const std::string& what) {
  if (status != NC_NOERR) throw std::runtime_error(what + ": " + nc_strerror(status));
}

namespace {
// Whether ncid (a file or a group of it) is an in-memory image:
// encoded_size()'s, which sizes the file without compressing it.
bool in_memory(int ncid) {
  int format = 0, mode = 0;
  return nc_inq_format_extended(ncid, &format, &mode) == NC_NOERR && (mode & NC_INMEMORY) != 0;
}
} // namespace

int define_variable(int ncid, const std::string& name, int type, const std::vector<int>& dims,
                    const std::string& units, const std::string& long_name) {
  int varid = 0;
  nc_check(nc_def_var(ncid, name.c_str(), type, static_cast<int>(dims.size()), dims.data(), &varid),
           "defining " + name);
  // Deflate level 1 with the shuffle filter: the files of doubles come out
  // within 1 % of level 4's size (27.6 against 27.4 MB, W2 N = 2562 with 20
  // outputs, whole-variable chunks) at well under half its compression time.
  if (!dims.empty() && !in_memory(ncid)) nc_check(nc_def_var_deflate(ncid, varid, 1, 1, 1), "compressing " + name);
  // A chunk per time for the time-dependent variables (the netCDF default
  // made the whole variable one chunk): a reader of one time (ncview, cdo
  // seltimestep, xarray's isel) inflates that time alone. That file: 28.1
  // MB (+1.8 %), one time read 20 times faster.
  char first[NC_MAX_NAME + 1] = "";
  if (dims.size() >= 2 && nc_inq_dimname(ncid, dims[0], first) == NC_NOERR && std::string(first) == "time") {
    std::vector<std::size_t> chunk(dims.size());
    for (std::size_t d = 0; d < dims.size(); ++d)
      nc_check(nc_inq_dimlen(ncid, dims[d], &chunk[d]), "the dimensions of " + name);
    // (A dimension of length 0 keeps the default: a chunk may not exceed a
    // fixed dimension.)
    if (std::all_of(chunk.begin(), chunk.end(), [](std::size_t c) { return c > 0; })) {
      chunk[0] = 1;
      nc_check(nc_def_var_chunking(ncid, varid, NC_CHUNKED, chunk.data()), "chunking " + name);
    }
  }
  if (!units.empty())
    nc_check(nc_put_att_text(ncid, varid, "units", units.size(), units.c_str()), "units of " + name);
  if (!long_name.empty())
    nc_check(nc_put_att_text(ncid, varid, "long_name", long_name.size(), long_name.c_str()),
             "long_name of " + name);
  return varid;
}

// The test cases have no date: the case's t = 0 is put at a nominal
// reference date, so that xarray, cdo and ncview decode time with no
// option (docs/user/file_contract.md); the values stay seconds since start.
TimeVariables define_time_variables(int ncid, int dim_time) {
  TimeVariables t;
  t.time = define_variable(ncid, "time", NC_DOUBLE, {dim_time}, time_units, "time since start");
  put_text(ncid, t.time, "standard_name", "time");
  put_text(ncid, t.time, "calendar", time_calendar);
  put_text(ncid, t.time, "axis", "T");
  put_text(ncid, t.time, "comment", "the case's t = 0 is placed at the nominal date 2000-01-01 00:00:00");
  t.days = define_variable(ncid, "days", NC_DOUBLE, {dim_time}, "days", "time since start in days of 86400 s");
  return t;
}

void put_text(int ncid, int varid, const std::string& key, const std::string& value) {
  nc_check(nc_put_att_text(ncid, varid, key.c_str(), value.size(), value.c_str()), "attribute " + key);
}

void put_global_attributes(int ncid, const Attributes& a) {
  put_text(ncid, NC_GLOBAL, "Conventions", "CF-1.8");
  for (const auto& [k, v] : a.text) put_text(ncid, NC_GLOBAL, k, v);
  for (const auto& [k, v] : a.numbers)
    nc_check(nc_put_att_double(ncid, NC_GLOBAL, k.c_str(), NC_DOUBLE, 1, &v), "attribute " + k);
  for (const auto& [k, v] : a.number_lists)
    nc_check(nc_put_att_double(ncid, NC_GLOBAL, k.c_str(), NC_DOUBLE, v.size(), v.data()), "attribute " + k);
}

namespace {

void write_contents(int ncid, const FieldFile& f) {
  const auto& g = f.grid;
  int dim_time, dim_lat, dim_lon, dim_bnds;
  nc_check(nc_def_dim(ncid, "time", f.time_seconds.size(), &dim_time), "time dimension");
  nc_check(nc_def_dim(ncid, "lat", g.nlat(), &dim_lat), "lat dimension");
  nc_check(nc_def_dim(ncid, "lon", g.nlon(), &dim_lon), "lon dimension");
  nc_check(nc_def_dim(ncid, "bnds", 2, &dim_bnds), "bnds dimension");

  const auto [v_time, v_days] = define_time_variables(ncid, dim_time);
  const int v_lat = define_variable(ncid, "lat", NC_DOUBLE, {dim_lat}, "degrees_north", "latitude");
  put_text(ncid, v_lat, "standard_name", "latitude");
  put_text(ncid, v_lat, "axis", "Y");
  put_text(ncid, v_lat, "bounds", "lat_bnds");
  const int v_lon = define_variable(ncid, "lon", NC_DOUBLE, {dim_lon}, "degrees_east", "longitude");
  put_text(ncid, v_lon, "standard_name", "longitude");
  put_text(ncid, v_lon, "axis", "X");
  put_text(ncid, v_lon, "bounds", "lon_bnds");
  const int v_latb = define_variable(ncid, "lat_bnds", NC_DOUBLE, {dim_lat, dim_bnds}, "degrees_north", "");
  const int v_lonb = define_variable(ncid, "lon_bnds", NC_DOUBLE, {dim_lon, dim_bnds}, "degrees_east", "");
  const int v_area = define_variable(ncid, "cell_area", NC_DOUBLE, {dim_lat, dim_lon}, "m2", "exact spherical area of the grid cell");
  put_text(ncid, v_area, "standard_name", "cell_area");

  std::vector<int> v_fields;
  for (const auto& var : f.variables) {
    std::vector<int> dims = var.time_dependent ? std::vector<int>{dim_time, dim_lat, dim_lon}
                                               : std::vector<int>{dim_lat, dim_lon};
    const int id = define_variable(ncid, var.name, NC_DOUBLE, dims, var.units, var.long_name);
    if (!var.standard_name.empty()) put_text(ncid, id, "standard_name", var.standard_name);
    put_text(ncid, id, "cell_measures", "area: cell_area");
    // Every writer evaluates its fields at the cell centres at the output
    // instants (SPH interpolation, spectral synthesis, the exact solution):
    // point values, not cell means.
    put_text(ncid, id, "cell_methods", var.time_dependent ? "time: point area: point" : "area: point");
    v_fields.push_back(id);
  }

  put_global_attributes(ncid, f.attributes);

  if (f.add_groups) f.add_groups(ncid); // groups define their own variables

  std::vector<double> days(f.time_seconds.size());
  for (std::size_t i = 0; i < days.size(); ++i) days[i] = f.time_seconds[i] / 86400.0;
  std::vector<double> latb, lonb, area;
  for (std::size_t j = 0; j < g.nlat(); ++j) {
    latb.push_back(g.lat_bounds_deg[j]);
    latb.push_back(g.lat_bounds_deg[j + 1]);
    for (std::size_t i = 0; i < g.nlon(); ++i) area.push_back(g.row_area[j]);
  }
  for (std::size_t i = 0; i < g.nlon(); ++i) {
    lonb.push_back(g.lon_bounds_deg[i]);
    lonb.push_back(g.lon_bounds_deg[i + 1]);
  }
  if (!f.time_seconds.empty()) {
    nc_check(nc_put_var_double(ncid, v_time, f.time_seconds.data()), "writing time");
    nc_check(nc_put_var_double(ncid, v_days, days.data()), "writing days");
  }
  nc_check(nc_put_var_double(ncid, v_lat, g.lat_deg.data()), "writing lat");
  nc_check(nc_put_var_double(ncid, v_lon, g.lon_deg.data()), "writing lon");
  nc_check(nc_put_var_double(ncid, v_latb, latb.data()), "writing lat_bnds");
  nc_check(nc_put_var_double(ncid, v_lonb, lonb.data()), "writing lon_bnds");
  nc_check(nc_put_var_double(ncid, v_area, area.data()), "writing cell_area");
  for (std::size_t k = 0; k < f.variables.size(); ++k) {
    const auto& var = f.variables[k];
    const std::size_t expected = (var.time_dependent ? f.time_seconds.size() : 1) * g.size();
    if (var.values.size() != expected)
      throw std::runtime_error("variable " + var.name + " has " + std::to_string(var.values.size()) +
                               " values, expected " + std::to_string(expected));
    if (expected) nc_check(nc_put_var_double(ncid, v_fields[k], var.values.data()), "writing " + var.name);
  }
}

} // namespace

namespace {

// The bytes the file takes at most: the file built in memory (netCDF's
// in-memory files on HDF5's core driver) without compression, which the
// deflated file does not exceed but by deflate's few bytes per stored
// block (within write_field_file()'s margin). Uncompressed because
// deflating twice, here and for the file, was a third of a run's output
// cost (perf). Not the file itself: netCDF cannot reopen such an image for
// writing (its groups do not track creation order), and users and tests
// edit run files (ncatted, netCDF4 "a").
std::size_t encoded_size(const FieldFile& file) {
  std::size_t values = 0;
  for (const auto& v : file.variables) values += v.values.size();
  int ncid = -1;
  NC_memio memio{};
  try {
    nc_check(nc_create_mem("in-memory", NC_NETCDF4, (1u << 20) + 8 * values, &ncid), "creating it in memory");
    write_contents(ncid, file);
    const int status = nc_close_memio(ncid, &memio);
    ncid = -1;
    nc_check(status, "closing it in memory");
  } catch (...) {
    if (ncid >= 0) nc_abort(ncid);
    std::free(memio.memory);
    throw;
  }
  std::free(memio.memory);
  return memio.size;
}

} // namespace

void write_field_file(const std::string& path, const FieldFile& file) {
  check_writable(path);
  remove_stale_partials(path);
  const std::string tmp = partial_name(path);
  PartialFileGuard guard(tmp); // SIGTERM, SIGINT remove it
  int ncid = -1;
  try {
    // A full disk must be found before HDF5 writes: when nc_close fails for
    // lack of space, HDF5 keeps the half-closed file and crashes in
    // H5F__close_cb at exit (netCDF 4.9.0, HDF5 1.10.8: exit 139 after the
    // error line). So the file is built in memory first, and written only if
    // the file system has its size free, with a margin of 10 % and 1 MiB for
    // the on-disk layout. (A disk filled by others between the check and the
    // write can still hit the library's bug.)
    // A writer that knows its file's size (a run file) saves the encoding.
    if (file.expected_bytes) {
      check_free_space(path, file.expected_bytes);
    } else {
      const std::size_t bytes = encoded_size(file);
      check_free_space(path, bytes + bytes / 10 + (1u << 20));
    }
    nc_check(nc_create(tmp.c_str(), NC_NETCDF4 | NC_CLOBBER, &ncid), "creating " + tmp);
    write_contents(ncid, file);
    const int status = nc_close(ncid);
    ncid = -1;
    nc_check(status, "closing " + tmp);
    sync_file(tmp); // on disk before the rename makes it visible
    std::filesystem::rename(tmp, path);
  } catch (const std::exception& e) {
    if (ncid >= 0) nc_close(ncid);
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write '" + path + "': " + e.what());
  }
}

GridVariable depth_variable() {
  return {"h", "m", "", "fluid depth (thickness of the fluid column)", {}, true};
}
GridVariable topography_variable() {
  return {"hs", "m", "surface_altitude", "bottom topography", {}, false};
}
GridVariable zonal_wind_variable() { return {"u", "m s-1", "eastward_wind", "zonal wind", {}, true}; }
GridVariable meridional_wind_variable() {
  return {"v", "m s-1", "northward_wind", "meridional wind", {}, true};
}
GridVariable vorticity_variable() {
  return {"zeta", "s-1", "atmosphere_relative_vorticity", "relative vorticity", {}, true};
}

} // namespace sphsw::format
