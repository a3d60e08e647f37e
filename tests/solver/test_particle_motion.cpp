// The kick and the drift over the particle arrays (solver/particles/particle_motion.hpp)
// and the small-angle sine and cosine they use.
#include "solver/particles/particle_motion.hpp"
#include "solver/base/small_angle_sine_cosine.hpp"

#include <gtest/gtest.h>
#include <cmath>
#include <random>

using namespace sphsw;

namespace {

Components random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return normalized(Components{n(rng), n(rng), n(rng)});
}

Components random_tangent(const Components& n, std::mt19937_64& rng) {
  const Components r = random_unit(rng);
  const double along = dot(r, n);
  return normalized(Components{r.x - along * n.x, r.y - along * n.y, r.z - along * n.z});
}

void set(Particles& p, std::size_t i, const Components& X, const Components& U) {
  p.x[i] = X.x, p.y[i] = X.y, p.z[i] = X.z;
  p.u[i] = U.x, p.v[i] = U.y, p.w[i] = U.z;
}

Components position(const Particles& p, std::size_t i) { return {p.x[i], p.y[i], p.z[i]}; }
Components velocity(const Particles& p, std::size_t i) { return {p.u[i], p.v[i], p.w[i]}; }

Particles random_particles(std::size_t n, double a, double speed, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Particles p;
  p.resize(n);
  p.owned = n;
  for (std::size_t i = 0; i < n; ++i) {
    const Components N = random_unit(rng), T = random_tangent(N, rng);
    set(p, i, {a * N.x, a * N.y, a * N.z}, {speed * T.x, speed * T.y, speed * T.z});
  }
  return p;
}

double ulp(double x) { return std::nextafter(std::fabs(x), INFINITY) - std::fabs(x); }

// sin and cos as the loops take them: the series, the library beyond it.
void reference_sine_cosine(double x, double& s, double& c) {
  if (is_small_angle(x)) return small_angle_sine_cosine(x, s, c);
  s = std::sin(x), c = std::cos(x);
}

} // namespace

TEST(SmallAngleSineCosine, IsExactToAboutAnUlp) {
  // Against long double (64-bit significand: 11 more bits than double), over
  // the whole range the loops use the series for, its ends included. The
  // series' truncation is below 7e-22 there (small_angle_sine_cosine.hpp);
  // what remains is the last addition's rounding, half an ulp, plus the
  // correction term's few ulps of rounding scaled by its size against the
  // result (x^2/6 <= 0.0105 for sin, x^2/2 <= 0.031 for cos): at most
  // 0.6 ulp. Measured 0.524 (sin) and 0.542 ulp (cos) on this sample. A
  // series one term short (no x^13) is 0.35 ulp worse at the bound.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-small_angle_bound, small_angle_bound);
  double worst_sine = 0, worst_cosine = 0;
  for (int k = 0; k < 200000; ++k) {
    const double x = k == 0 ? small_angle_bound : k == 1 ? -small_angle_bound : k == 2 ? 1e-300 : angle(rng);
    double s, c;
    small_angle_sine_cosine(x, s, c);
    const long double X = x;
    worst_sine = std::max(worst_sine, static_cast<double>(std::fabs(s - sinl(X)) / ulp(s)));
    worst_cosine = std::max(worst_cosine, static_cast<double>(std::fabs(c - cosl(X)) / ulp(c)));
  }
  EXPECT_LE(worst_sine, 0.6);
  EXPECT_LE(worst_cosine, 0.6);
  double s, c;
  small_angle_sine_cosine(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
}

TEST(ParticleMotion, GeodesicDriftStaysOnSphereAndTangent) {
  const double a = 6.37122e6;
  Particles p = random_particles(200, a, 150.0, 4);
  std::vector<Components> L0(p.owned);
  for (std::size_t i = 0; i < p.owned; ++i) {
    const Components X = position(p, i), U = velocity(p, i);
    L0[i] = {X.y * U.z - X.z * U.y, X.z * U.x - X.x * U.z, X.x * U.y - X.y * U.x};
  }
  for (int s = 0; s < 1000; ++s) drift_on_great_circles(p, 600.0, a);
  for (std::size_t i = 0; i < p.owned; ++i) {
    const Components X = position(p, i), U = velocity(p, i);
    const double r = std::sqrt(dot(X, X)), speed = std::sqrt(dot(U, U));
    // Renormalised every step: |X| = a and X . u = 0 to round-off.
    EXPECT_NEAR(r / a, 1.0, 1e-15 * 8);
    EXPECT_NEAR(dot(X, U) / (r * speed), 0.0, 1e-14);
    EXPECT_NEAR(speed, 150.0, 150.0 * 1e-13);
    // Free motion on a great circle keeps X x u: 1000 steps of round-off.
    const Components L{X.y * U.z - X.z * U.y, X.z * U.x - X.x * U.z, X.x * U.y - X.y * U.x};
    const Components d{L.x - L0[i].x, L.y - L0[i].y, L.z - L0[i].z};
    EXPECT_NEAR(std::sqrt(dot(d, d) / dot(L0[i], L0[i])), 0.0, 1e-12);
  }
}

TEST(ParticleMotion, KickWithoutForceIsTheCoriolisRotation) {
  // Du/Dt = -f n x u has the solution u(t) = R_n(-f t) u(0); at the pole
  // f = 2 Omega, and the kick turns by -f dt / 2 twice.
  const double a = 6.37122e6, Omega = 7.292e-5, dt = 100;
  Particles p;
  p.resize(1);
  p.owned = 1;
  set(p, 0, {0, 0, a}, {10, 0, 0});
  const std::vector<double> zero(1, 0.0);
  kick_velocities(p, zero, zero, zero, {0, 0, Omega}, true, dt, a);
  const double f = 2 * Omega;
  EXPECT_NEAR(p.u[0], 10 * std::cos(f * dt), 1e-13);
  EXPECT_NEAR(p.v[0], -10 * std::sin(f * dt), 1e-13);
  EXPECT_NEAR(p.w[0], 0.0, 1e-13);
}

TEST(ParticleMotion, EachParticleMovesByItsOwnFormulaWhateverItsBatch) {
  // 13 particles: one batch of eight and a tail of five, one at rest and
  // two whose turns are beyond the series (the library's sin and cos). Each
  // must be what the per-particle formula (double, no lanes, compiled for
  // the baseline here; the loops run the widest set there is) gives, to the
  // bit: no lane reads another, and the padding of the tail is never
  // stored.
  const double a = 6.37122e6, Omega = 7.292e-5, dt = 600;
  Particles p = random_particles(13, a, 40.0, 7);
  set(p, 3, position(p, 3), {0, 0, 0});
  for (std::size_t i : {5u, 11u}) { // 0.3 and 0.6 rad in one step
    const Components U = velocity(p, i);
    const double scale = (i == 5 ? 0.3 : 0.6) * a / dt / 40.0;
    set(p, i, position(p, i), {scale * U.x, scale * U.y, scale * U.z});
  }
  std::vector<double> ax(13), ay(13), az(13);
  std::mt19937_64 rng(8);
  for (std::size_t i = 0; i < 13; ++i) {
    const Components t = random_tangent(normalized(position(p, i)), rng);
    ax[i] = 1e-3 * t.x, ay[i] = 1e-3 * t.y, az[i] = 1e-3 * t.z;
  }
  ax[3] = ay[3] = az[3] = 0.0; // still at rest when it drifts
  Particles expected = p;
  for (std::size_t i = 0; i < 13; ++i) {
    Components X = position(expected, i), U = velocity(expected, i);
    const Components n{X.x / a, X.y / a, X.z / a};
    double s, c;
    const double half_turn = -2.0 * (0 * n.x + 0 * n.y + Omega * n.z) * 0.5 * dt;
    reference_sine_cosine(half_turn, s, c);
    U = rotate_about_normal(U, n, c, s);
    U = {U.x + dt * ax[i], U.y + dt * ay[i], U.z + dt * az[i]};
    U = rotate_about_normal(U, n, c, s);
    const double along = dot(U, n);
    U = {U.x - along * n.x, U.y - along * n.y, U.z - along * n.z};
    const double speed = std::sqrt(dot(U, U));
    if (speed > 0) {
      reference_sine_cosine(speed * dt / a, s, c);
      geodesic_drift(X, U, speed, c, s, a);
    }
    set(expected, i, X, U);
  }
  kick_velocities(p, ax, ay, az, {0, 0, Omega}, true, dt, a);
  drift_on_great_circles(p, dt, a);
  for (std::size_t i = 0; i < 13; ++i) {
    EXPECT_EQ(p.x[i], expected.x[i]) << i;
    EXPECT_EQ(p.y[i], expected.y[i]) << i;
    EXPECT_EQ(p.z[i], expected.z[i]) << i;
    EXPECT_EQ(p.u[i], expected.u[i]) << i;
    EXPECT_EQ(p.v[i], expected.v[i]) << i;
    EXPECT_EQ(p.w[i], expected.w[i]) << i;
  }
}
