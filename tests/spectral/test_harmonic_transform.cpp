// The libsharp wrapper: round trips, and the sign and scale conventions of
// the wind transforms against analytic solid-body rotations.
#include "reference/spectral/harmonic_transform.hpp"
#include "reference/spectral/initial_state.hpp"
#include "cases/registry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace sphsw::spectral {
namespace {

constexpr double a = earth::radius;

Coefficients random_coefficients(const Truncation& t, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Coefficients c = t.zeros();
  for (int m = 0; m <= t.T(); ++m)
    for (int l = m; l <= t.T(); ++l) c[t.index(l, m)] = {normal(rng), m == 0 ? 0.0 : normal(rng)};
  return c;
}

double max_difference(const Coefficients& x, const Coefficients& y, std::size_t from = 0) {
  double d = 0;
  for (std::size_t i = from; i < x.size(); ++i) d = std::max(d, std::abs(x[i] - y[i]));
  return d;
}

TEST(HarmonicTransform, ScalarRoundTripOnTheAliasFreeGrid) {
  const Truncation t(42);
  const HarmonicTransform tr(t, RingGrid::alias_free_gaussian(42), a);
  EXPECT_EQ(tr.grid().nlon, 128u);
  EXPECT_EQ(tr.grid().nrings(), 64u);
  const Coefficients c = random_coefficients(t, 1);
  GridValues g;
  Coefficients back;
  tr.synthesise(c, g);
  tr.analyse(g, back);
  EXPECT_LT(max_difference(c, back), 1e-12);
}

TEST(HarmonicTransform, WindRoundTripReturnsVorticityAndDivergence) {
  const Truncation t(63);
  const HarmonicTransform tr(t, RingGrid::alias_free_gaussian(63), a);
  Coefficients zeta = random_coefficients(t, 2), delta = random_coefficients(t, 3);
  zeta[0] = delta[0] = 0; // l = 0 has no wind
  GridValues east, north;
  Coefficients div, curl;
  tr.synthesise_wind(zeta, delta, east, north);
  tr.analyse_divergence_curl(east, north, div, curl);
  EXPECT_LT(max_difference(delta, div), 1e-12);
  EXPECT_LT(max_difference(zeta, curl), 1e-12);
}

// zeta = c sin(lat) is solid-body rotation u = (a c / 2) cos(lat), v = 0;
// delta = c sin(lat) is the meridional flow v = -(a c / 2) cos(lat).
TEST(HarmonicTransform, WindSignsMatchSolidBodyRotationAndPoleToPoleFlow) {
  const Truncation t(10);
  const HarmonicTransform tr(t, RingGrid::alias_free_gaussian(10), a);
  const double c = 1e-5, y10 = std::sqrt(3.0 / (4 * std::numbers::pi)); // Y_10 = y10 sin(lat)
  Coefficients sinlat = t.zeros(), zero = t.zeros();
  sinlat[t.index(1, 0)] = c / y10;
  GridValues east, north;
  tr.synthesise_wind(sinlat, zero, east, north);
  for (std::size_t j = 0; j < tr.grid().nrings(); ++j) {
    const double expected = 0.5 * a * c * std::cos(tr.grid().latitude[j]);
    EXPECT_NEAR(east[tr.grid().index(j, 3)], expected, 1e-12 * a * c);
    EXPECT_NEAR(north[tr.grid().index(j, 3)], 0.0, 1e-12 * a * c);
  }
  tr.synthesise_wind(zero, sinlat, east, north);
  for (std::size_t j = 0; j < tr.grid().nrings(); ++j) {
    const double expected = -0.5 * a * c * std::cos(tr.grid().latitude[j]);
    EXPECT_NEAR(north[tr.grid().index(j, 5)], expected, 1e-12 * a * c);
    EXPECT_NEAR(east[tr.grid().index(j, 5)], 0.0, 1e-12 * a * c);
  }
}

// A tilted solid-body rotation (W2, alpha = 0.7): the analysed vorticity is
// the exact 2 (u0/a) k . n at every grid point, the divergence zero.
TEST(HarmonicTransform, TiltedRotationVorticityIsExact) {
  CaseOptions o;
  o.alpha = 0.7;
  const auto w2 = make_case("W2", o);
  const Truncation t(21);
  const HarmonicTransform tr(t, RingGrid::alias_free_gaussian(21), a);
  const SpectralCase s = initial_state(*w2, tr);
  GridValues zeta, delta;
  tr.synthesise(s.state.vorticity, zeta);
  tr.synthesise(s.state.divergence, delta);
  const RingGrid& g = tr.grid();
  double scale = 0;
  for (std::size_t j = 0; j < g.nrings(); ++j)
    for (std::size_t i = 0; i < g.nlon; ++i) {
      const double lat = g.latitude[j], lon = g.longitude(i);
      const Vec3 X = a * Vec3(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
      scale = std::max(scale, std::abs(w2->exact_vorticity(0, X)));
      EXPECT_NEAR(zeta[g.index(j, i)], w2->exact_vorticity(0, X), 1e-12 * 2.0 * 38.6 / a);
      EXPECT_NEAR(delta[g.index(j, i)], 0.0, 1e-12 * 2.0 * 38.6 / a);
    }
  EXPECT_GT(scale, 1e-5);
}

} // namespace
} // namespace sphsw::spectral
