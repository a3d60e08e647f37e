// A quick rerun against a stored low-truncation reference: the model and
// its output path (synthesis on the 1-degree grid) still reproduce what
// reference/data/spectral_rerun_W5_T42.nc holds. Regenerate that file with the
// command in docs/design/spectral_model.md when the model changes on purpose.
#include "reference/spectral/spectral_model.hpp"
#include "tests/support/validate_score.hpp"
#include "cases/registry.hpp"

#include <gtest/gtest.h>
#include <netcdf.h>

#include <cmath>
#include <filesystem>
#include <string>

namespace sphsw::spectral {
namespace {

std::vector<double> read_variable(int ncid, const std::string& name, std::size_t count) {
  int varid = 0;
  EXPECT_EQ(nc_inq_varid(ncid, name.c_str(), &varid), NC_NOERR) << name;
  std::vector<double> v(count);
  EXPECT_EQ(nc_get_var_double(ncid, varid, v.data()), NC_NOERR) << name;
  return v;
}

double attribute(int ncid, const std::string& name) {
  double x = NAN;
  EXPECT_EQ(nc_get_att_double(ncid, NC_GLOBAL, name.c_str(), &x), NC_NOERR) << name;
  return x;
}

TEST(StoredReference, W5AtT42IsReproduced) {
  const std::string path = std::string(SPHSW_REFERENCE_DATA) + "/spectral_rerun_W5_T42.nc";
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  int ncid = 0;
  ASSERT_EQ(nc_open(path.c_str(), NC_NOWRITE, &ncid), NC_NOERR);
  const auto& grid = test_support::one_degree();
  const double dt = attribute(ncid, "dt"), nu4 = attribute(ncid, "dissipation_coefficient");
  EXPECT_EQ(attribute(ncid, "truncation"), 42.0);
  const std::size_t times = 3;
  const auto h = read_variable(ncid, "h", times * grid.size());
  const auto u = read_variable(ncid, "u", times * grid.size());
  const auto zeta = read_variable(ncid, "zeta", times * grid.size());
  nc_close(ncid);

  const auto w5 = make_case("W5", {});
  SpectralModel model(*w5, {42, dt, Dissipation::hyperdiffusion(nu4), {}});
  for (std::size_t k = 0; k < times; ++k) {
    model.advance_to(5.0 * (k + 1) * earth::day);
    const SynthesisedFields f = model.synthesise(grid);
    double dh = 0, du = 0, dz = 0, sz = 0;
    for (std::size_t p = 0; p < grid.size(); ++p) {
      dh = std::max(dh, std::abs(f.depth[p] - h[k * grid.size() + p]));
      du = std::max(du, std::abs(f.east[p] - u[k * grid.size() + p]));
      dz = std::max(dz, std::abs(f.vorticity[p] - zeta[k * grid.size() + p]));
      sz = std::max(sz, std::abs(zeta[k * grid.size() + p]));
    }
    // Same code, any x86-64 build: agreement far below any physical error
    // (the T42 truncation error is ~1e-3 of h); exact on the same binary.
    EXPECT_LT(dh, 1e-6) << "day " << 5 * (k + 1);
    EXPECT_LT(du, 1e-8) << "day " << 5 * (k + 1);
    EXPECT_LT(dz, 1e-9 * sz) << "day " << 5 * (k + 1);
  }
}

} // namespace
} // namespace sphsw::spectral
