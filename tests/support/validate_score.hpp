// Errors of a test's fields against a case's exact solution, measured by
// the validation layer itself: both are written as field files
// (docs/user/file_contract.md) and scored with `validate/sphsw-validate score`, so
// the C++ tests use the one implementation of Williamson's norms
// (validate/sphsw_validate/metrics/norms.py) and go through the file contract as every run does.
// Needs the compile definition SPHSW_SOURCE_DIR (the project root).
#pragma once

#include "cases/case.hpp"
#include "solver/file_contract/field_file.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphsw::test_support {

inline const format::LatLonGrid& one_degree() {
  static const auto grid = format::LatLonGrid::one_degree(earth::radius);
  return grid;
}

struct Scores {
  double l2_h = 0, l2_wind = 0; // normalised l2 of the depth and the wind
};

namespace detail {

inline format::FieldFile one_time_file(double t, std::vector<double> h, std::vector<double> u, std::vector<double> v) {
  format::FieldFile f;
  f.grid = one_degree();
  f.time_seconds = {t};
  auto add = [&](format::GridVariable var, std::vector<double> values) {
    var.values = std::move(values);
    f.variables.push_back(std::move(var));
  };
  add(format::depth_variable(), std::move(h));
  add(format::zonal_wind_variable(), std::move(u));
  add(format::meridional_wind_variable(), std::move(v));
  return f;
}

// The number after "key": in validate's JSON (the first is the headline).
inline double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) throw std::runtime_error("validate score printed no " + key + ": " + json.substr(0, 300));
  return std::stod(json.substr(at + key.size() + 4));
}

} // namespace detail

// The depth h and the wind (u, v) on the 1-degree grid at time t against
// the case's exact solution at t.
inline Scores score_against_exact(const std::vector<double>& h, const std::vector<double>& u,
                                  const std::vector<double>& v, const Case& c, double t) {
  const auto& g = one_degree();
  std::vector<double> he(g.size()), ue(g.size()), ve(g.size());
  for (std::size_t j = 0; j < g.nlat(); ++j)
    for (std::size_t i = 0; i < g.nlon(); ++i) {
      const Vec3 X = g.position(j, i, earth::radius);
      const Vec3 U = c.exact_velocity(t, X);
      he[g.index(j, i)] = c.exact_depth(t, X);
      ue[g.index(j, i)] = U.dot(g.east(j, i));
      ve[g.index(j, i)] = U.dot(g.north(j, i));
    }
  static int count = 0;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("sphsw_validate_score_" + std::to_string(::getpid()) + "_" + std::to_string(count++));
  std::filesystem::create_directories(dir);
  const auto run = (dir / "run.nc").string(), ref = (dir / "exact.nc").string();
  format::write_field_file(run, detail::one_time_file(t, h, u, v));
  format::write_field_file(ref, detail::one_time_file(t, he, ue, ve));
  const std::string cmd = "cd '" SPHSW_SOURCE_DIR "' && validate/sphsw-validate score '" + run +
                          "' --reference '" + ref + "' --indent 0";
  std::string out;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot run " + cmd);
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = ::pclose(pipe);
  std::filesystem::remove_all(dir);
  // Exit 0 PASS, 1 FAIL (the JSON is printed either way), 2 bad input.
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) > 1)
    throw std::runtime_error("validate score failed: " + cmd);
  return {detail::json_number(out, "l2_h"), detail::json_number(out, "l2_wind")};
}

} // namespace sphsw::test_support
