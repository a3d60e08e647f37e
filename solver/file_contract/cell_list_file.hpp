// Field files on a list of points (docs/user/file_contract.md, "Cell-list
// files"): the values of a case's fields at any given latitudes and
// longitudes, for a scorer that evaluates a reference where another
// model's values are (sphsw reference --points). CF-1.8: one dimension
// `cell`, latitude and longitude as auxiliary coordinates lat(cell),
// lon(cell), fields (time, cell), hs (cell). Written atomically like a
// field file (atomic_output.hpp).
#pragma once

#include "solver/file_contract/field_file.hpp"

#include <string>
#include <vector>

namespace sphsw::format {

// The points of a points file: latitudes and longitudes [degrees] of the
// same count (any shape; read in storage order).
struct PointList {
  std::vector<double> lat_deg, lon_deg;
  std::size_t size() const { return lat_deg.size(); }
};

// Reads the variables `lat` and `lon` (degrees; the same number of values,
// latitudes in [-90, 90], all finite) of a netCDF file. Throws
// std::invalid_argument with one line naming the file.
PointList read_points(const std::string& path);

struct CellListFile {
  PointList points;
  std::vector<double> time_seconds;     // may be empty (hs only)
  std::vector<GridVariable> variables;  // values [t][cell], or [cell] when !time_dependent
  Attributes attributes;
};

// Writes 'file' to 'path' atomically (as write_field_file).
void write_cell_list_file(const std::string& path, const CellListFile& file);

} // namespace sphsw::format
