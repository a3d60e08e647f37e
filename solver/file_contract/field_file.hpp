// Writer for the field files of docs/user/file_contract.md (a run's output or a stored
// reference): netCDF-4, CF-1.8, dimensions (time, lat, lon) on a LatLonGrid.
//
// Nothing appears at the final path unless the write completed: the file is
// written under a temporary name in the same directory and renamed
// (atomic_output.hpp).
#pragma once

#include "solver/file_contract/atomic_output.hpp" // check_writable, the temporary name
#include "solver/file_contract/lat_lon_grid.hpp"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace sphsw::format {

// Time of every field file: seconds since the case's start, put at a
// nominal date so that CF readers decode it (docs/user/file_contract.md).
inline constexpr const char* time_units = "seconds since 2000-01-01 00:00:00";
inline constexpr const char* time_calendar = "standard";

struct GridVariable {
  std::string name;            // h, hs, u, v, zeta
  std::string units;
  std::string standard_name;   // CF standard name, may be empty
  std::string long_name;
  std::vector<double> values;  // time-major: [t][lat][lon]; hs may have one time only
  bool time_dependent = true;  // false: dimensions (lat, lon)
};

// Global attributes; numbers stay numbers in the file.
struct Attributes {
  std::map<std::string, std::string> text;
  std::map<std::string, double> numbers;
  std::map<std::string, std::vector<double>> number_lists; // e.g. one value per rank
};

struct FieldFile {
  LatLonGrid grid;
  std::vector<double> time_seconds;
  std::vector<GridVariable> variables;
  Attributes attributes;
  // Called with the open root group id before closing, to add groups (the
  // solver's particles and diagnostics). May be empty.
  std::function<void(int ncid)> add_groups;
  // The writer's own estimate of the file's bytes (a bound of the deflated
  // file, e.g. solver/output/run_file_size.hpp), checked against the free
  // space as it is; 0: the file is sized by building it in memory
  // uncompressed, with a margin (a safe bound, up to 2.6 times the file).
  std::size_t expected_bytes = 0;
};

// Writes 'file' to 'path' atomically. Throws std::runtime_error with one line
// naming the path and the netCDF error on failure; a partial file is removed.
void write_field_file(const std::string& path, const FieldFile& file);

// Standard metadata for the usual variables.
GridVariable depth_variable();       // h
GridVariable topography_variable();  // hs
GridVariable zonal_wind_variable();  // u
GridVariable meridional_wind_variable(); // v
GridVariable vorticity_variable();   // zeta

// netCDF helpers for writers of extra groups and of other layouts
// (cell_list_file.hpp).
void nc_check(int status, const std::string& what);
// A text attribute of a variable (or NC_GLOBAL).
void put_text(int ncid, int varid, const std::string& key, const std::string& value);
// Conventions = CF-1.8 and every attribute of 'a' on the root group.
void put_global_attributes(int ncid, const Attributes& a);
int define_variable(int ncid, const std::string& name, int type, const std::vector<int>& dims,
                    const std::string& units, const std::string& long_name);
// The time coordinate (seconds since the nominal date, with its CF
// attributes) and the days beside it, over dimension dim_time.
struct TimeVariables {
  int time = 0, days = 0;
};
TimeVariables define_time_variables(int ncid, int dim_time);

} // namespace sphsw::format
