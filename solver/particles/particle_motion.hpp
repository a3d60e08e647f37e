// The owned particles' motion between force evaluations: the kick and the
// drift of the kick-drift-kick step (docs/design/method.md, the entries of this
// file and of simulation.cpp). The per-particle formulas are templates on
// the number type, double or Lanes (eight particles at once,
// simd_lanes.hpp), so that the loops over the particle arrays run on whole
// vectors with the scalar formula's arithmetic in every lane; the turns'
// sines and cosines come from small_angle_sine_cosine.hpp.
#pragma once

#include "solver/particles/particle_arrays.hpp"
#include "solver/base/simd_lanes.hpp"

#include <cmath>
#include <vector>

namespace sphsw {

// A Cartesian vector of one particle, and of eight. The formulas below are
// templates on these (V) and on their number type (S, deduced: a Lanes
// template argument written out would lose its alignment).
struct Components {
  double x, y, z;
};
struct LaneComponents {
  Lanes x, y, z;
};

SPHSW_LANES_INLINE double square_root(double v) { return std::sqrt(v); }
SPHSW_LANES_INLINE Lanes square_root(Lanes v) { return lane_sqrt(v); }

template <class V> SPHSW_LANES_INLINE auto dot(const V& a, const V& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

// a / |a|, for a non-zero a.
template <class V> SPHSW_LANES_INLINE V normalized(const V& a) {
  const auto norm = square_root(dot(a, a));
  return {a.x / norm, a.y / norm, a.z / norm};
}

// The tangent vector v rotated about the unit normal n by phi, given by its
// cosine and sine (counter-clockwise seen from outside the sphere):
// Rodrigues' formula with v . n = 0, cos(phi) v + sin(phi) n x v.
template <class V, class S>
SPHSW_LANES_INLINE V rotate_about_normal(const V& v, const V& n, S cos_phi, S sin_phi) {
  return {cos_phi * v.x + sin_phi * (n.y * v.z - n.z * v.y), cos_phi * v.y + sin_phi * (n.z * v.x - n.x * v.z),
          cos_phi * v.z + sin_phi * (n.x * v.y - n.y * v.x)};
}

// Moves a particle along its great circle at constant speed, transporting
// its velocity in parallel: the exact solution of the constrained free
// motion DX/Dt = u, Du/Dt = -(|u|^2/a^2) X over the turn phi = |u| dt / a,
// given by its cosine and sine (speed = |u| > 0). The drift of the
// constrained (RATTLE-like) integrator: |X| = a and X . u = 0 are restored
// to round-off.
template <class V, class S>
SPHSW_LANES_INLINE void geodesic_drift(V& X, V& u, S speed, S cos_phi, S sin_phi, double radius) {
  const V n{X.x / radius, X.y / radius, X.z / radius}, e{u.x / speed, u.y / speed, u.z / speed};
  const V n_new =
      normalized(V{cos_phi * n.x + sin_phi * e.x, cos_phi * n.y + sin_phi * e.y, cos_phi * n.z + sin_phi * e.z});
  const V e_new{cos_phi * e.x - sin_phi * n.x, cos_phi * e.y - sin_phi * n.y, cos_phi * e.z - sin_phi * n.z};
  // e_new made tangent at n_new to round-off, and unit.
  const auto along = dot(e_new, n_new);
  const V t = normalized(V{e_new.x - along * n_new.x, e_new.y - along * n_new.y, e_new.z - along * n_new.z});
  X = {radius * n_new.x, radius * n_new.y, radius * n_new.z};
  u = {speed * t.x, speed * t.y, speed * t.z};
}

// Every owned particle along its great circle for dt (geodesic_drift());
// a particle at rest stays.
void drift_on_great_circles(Particles& p, double dt, double radius);

// u += dt (ax, ay, az) for the owned particles, then u made tangent; with
// 'coriolis' between two rotations about the particle's normal n by the
// half turn -(2 Omega . n) dt / 2 each: the exact solution of the Coriolis
// term's Du/Dt = -f n x u, split around the force so that the kick stays
// symmetric in time.
void kick_velocities(Particles& p, const std::vector<double>& ax, const std::vector<double>& ay,
                     const std::vector<double>& az, const Components& omega, bool coriolis, double dt,
                     double radius);

} // namespace sphsw
