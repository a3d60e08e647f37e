#include "solver/file_contract/cell_list_file.hpp"

#include <netcdf.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace sphsw::format {

namespace {

std::vector<double> read_coordinate(int ncid, const std::string& path, const char* name) {
  int varid = 0;
  if (nc_inq_varid(ncid, name, &varid) != NC_NOERR)
    throw std::invalid_argument("points file '" + path + "' has no variable '" + name + "'");
  int ndims = 0;
  nc_check(nc_inq_varndims(ncid, varid, &ndims), std::string("the dimensions of ") + name);
  std::vector<int> dims(static_cast<std::size_t>(ndims));
  nc_check(nc_inq_vardimid(ncid, varid, dims.data()), std::string("the dimensions of ") + name);
  std::size_t n = 1;
  for (int d : dims) {
    std::size_t len = 0;
    nc_check(nc_inq_dimlen(ncid, d, &len), std::string("the dimensions of ") + name);
    n *= len;
  }
  std::vector<double> values(n);
  if (n) nc_check(nc_get_var_double(ncid, varid, values.data()), std::string("reading ") + name);
  return values;
}

} // namespace

PointList read_points(const std::string& path) {
  int ncid = -1;
  if (nc_open(path.c_str(), NC_NOWRITE, &ncid) != NC_NOERR)
    throw std::invalid_argument("cannot open points file '" + path + "' (not a readable netCDF file)");
  PointList p;
  try {
    p.lat_deg = read_coordinate(ncid, path, "lat");
    p.lon_deg = read_coordinate(ncid, path, "lon");
  } catch (...) {
    nc_close(ncid);
    throw;
  }
  nc_close(ncid);
  if (p.lat_deg.size() != p.lon_deg.size())
    throw std::invalid_argument("points file '" + path + "': lat has " + std::to_string(p.lat_deg.size()) +
                                " values, lon " + std::to_string(p.lon_deg.size()));
  if (p.lat_deg.empty()) throw std::invalid_argument("points file '" + path + "' has no points");
  for (std::size_t k = 0; k < p.size(); ++k)
    if (!std::isfinite(p.lat_deg[k]) || !std::isfinite(p.lon_deg[k]) || std::abs(p.lat_deg[k]) > 90.0)
      throw std::invalid_argument("points file '" + path + "': point " + std::to_string(k) +
                                  " is not a finite latitude in [-90, 90] and longitude");
  return p;
}

namespace {

void write_contents(int ncid, const CellListFile& f) {
  const std::size_t n = f.points.size();
  int dim_time, dim_cell;
  nc_check(nc_def_dim(ncid, "time", f.time_seconds.size(), &dim_time), "time dimension");
  nc_check(nc_def_dim(ncid, "cell", n, &dim_cell), "cell dimension");
  const auto [v_time, v_days] = define_time_variables(ncid, dim_time);
  const int v_lat = define_variable(ncid, "lat", NC_DOUBLE, {dim_cell}, "degrees_north", "latitude");
  put_text(ncid, v_lat, "standard_name", "latitude");
  const int v_lon = define_variable(ncid, "lon", NC_DOUBLE, {dim_cell}, "degrees_east", "longitude");
  put_text(ncid, v_lon, "standard_name", "longitude");
  std::vector<int> ids;
  for (const auto& var : f.variables) {
    const std::vector<int> dims = var.time_dependent ? std::vector<int>{dim_time, dim_cell} : std::vector<int>{dim_cell};
    const int id = define_variable(ncid, var.name, NC_DOUBLE, dims, var.units, var.long_name);
    if (!var.standard_name.empty()) put_text(ncid, id, "standard_name", var.standard_name);
    put_text(ncid, id, "coordinates", "lat lon");
    put_text(ncid, id, "cell_methods", var.time_dependent ? "time: point area: point" : "area: point");
    ids.push_back(id);
  }
  put_global_attributes(ncid, f.attributes);

  std::vector<double> days(f.time_seconds.size());
  for (std::size_t i = 0; i < days.size(); ++i) days[i] = f.time_seconds[i] / 86400.0;
  if (!f.time_seconds.empty()) {
    nc_check(nc_put_var_double(ncid, v_time, f.time_seconds.data()), "writing time");
    nc_check(nc_put_var_double(ncid, v_days, days.data()), "writing days");
  }
  nc_check(nc_put_var_double(ncid, v_lat, f.points.lat_deg.data()), "writing lat");
  nc_check(nc_put_var_double(ncid, v_lon, f.points.lon_deg.data()), "writing lon");
  for (std::size_t k = 0; k < f.variables.size(); ++k) {
    const auto& var = f.variables[k];
    const std::size_t expected = (var.time_dependent ? f.time_seconds.size() : 1) * n;
    if (var.values.size() != expected)
      throw std::runtime_error("variable " + var.name + " has " + std::to_string(var.values.size()) +
                               " values, expected " + std::to_string(expected));
    if (expected) nc_check(nc_put_var_double(ncid, ids[k], var.values.data()), "writing " + var.name);
  }
}

} // namespace

void write_cell_list_file(const std::string& path, const CellListFile& file) {
  check_writable(path);
  remove_stale_partials(path);
  const std::string tmp = partial_name(path);
  PartialFileGuard guard(tmp);
  int ncid = -1;
  try {
    // The uncompressed size bounds the deflated file's (see write_field_file
    // for why a full disk is found before HDF5 writes).
    std::size_t values = 2 * file.points.size() + 2 * file.time_seconds.size();
    for (const auto& v : file.variables) values += v.values.size();
    check_free_space(path, 8 * values + 8 * values / 10 + (1u << 20));
    nc_check(nc_create(tmp.c_str(), NC_NETCDF4 | NC_CLOBBER, &ncid), "creating " + tmp);
    write_contents(ncid, file);
    const int status = nc_close(ncid);
    ncid = -1;
    nc_check(status, "closing " + tmp);
    sync_file(tmp);
    std::filesystem::rename(tmp, path);
  } catch (const std::exception& e) {
    if (ncid >= 0) nc_close(ncid);
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write '" + path + "': " + e.what());
  }
}

} // namespace sphsw::format
