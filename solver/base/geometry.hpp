// Geometry on the sphere for unit position vectors n = X / a.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace sphsw {

using Vec3 = Eigen::Vector3d;

// Central angle between unit vectors. atan2 of |n_i x n_j| and n_i . n_j
// keeps full relative precision for close particles, where acos(n_i . n_j)
// loses half the digits (docs/design/method.md).
inline double central_angle(const Vec3& ni, const Vec3& nj) {
  return std::atan2(ni.cross(nj).norm(), ni.dot(nj));
}

// Central angle from the chord d = |n_i - n_j|, theta = 2 asin(d / 2): the
// form for the pair loops, since the chord comes from coordinate differences
// (exact to an ulp however close the points) and needs no cross product.
// For d/2 < 0.1 the Taylor series of asin through x^15 is exact to
// round-off (the first omitted term, 0.0121 x^17, is below 1e-18 x), and
// about four times cheaper than the library call.
inline bool chord_in_series_range(double d) { return 0.5 * d < 0.1; }

// 2 asin(d/2) by its Taylor series, for chords in chord_in_series_range():
// no branch and no call, so that pair loops vectorise.
inline double central_angle_from_chord_series(double d) {
  const double x = 0.5 * d;
  const double y = x * x;
  return 2.0 * x *
         (1.0 + y * (1.0 / 6 + y * (3.0 / 40 + y * (5.0 / 112 + y * (35.0 / 1152 + y * (63.0 / 2816 +
                                                                   y * (231.0 / 13312 + y * (143.0 / 10240))))))));
}

inline double central_angle_from_chord(double d) {
  if (!chord_in_series_range(d)) return 2.0 * std::asin(0.5 * d);
  return central_angle_from_chord_series(d);
}

inline double great_circle_distance(const Vec3& ni, const Vec3& nj, double radius) {
  return radius * central_angle(ni, nj);
}

// Unit tangent at n_i along the great circle through n_j, pointing away from
// n_j: (cos n_i - n_j) / sin with cos = n_i . n_j, sin = |n_i x n_j|. The
// kernel gradient grad_i W_ij is W'(r_ij) times this vector.
inline Vec3 away_tangent(const Vec3& ni, const Vec3& nj) {
  const double c = ni.dot(nj), s = ni.cross(nj).norm();
  return (c * ni - nj) / s;
}

// Removes the component of v along the unit normal n.
inline Vec3 tangent_part(const Vec3& v, const Vec3& n) { return v - v.dot(n) * n; }

} // namespace sphsw
