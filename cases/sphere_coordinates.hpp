// Longitude, latitude and the local unit vectors of docs/user/cases.md ("Constants and coordinates").
#pragma once

#include "cases/case.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sphsw {

inline double latitude(const Vec3& X) { return std::asin(std::clamp(X.z() / X.norm(), -1.0, 1.0)); }

// In [0, 2 pi).
inline double longitude(const Vec3& X) {
  const double la = std::atan2(X.y(), X.x());
  return la < 0 ? la + 2 * std::numbers::pi : la;
}

inline Vec3 point_on_sphere(double lon, double lat, double radius) {
  return radius * Vec3(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
}

inline Vec3 east_unit(double lon) { return {-std::sin(lon), std::cos(lon), 0.0}; }
inline Vec3 north_unit(double lon, double lat) {
  return {-std::sin(lat) * std::cos(lon), -std::sin(lat) * std::sin(lon), std::cos(lat)};
}

// Tangent 3-vector from zonal and meridional components at X.
inline Vec3 tangent_wind(const Vec3& X, double u, double v) {
  const double lon = longitude(X), lat = latitude(X);
  return u * east_unit(lon) + v * north_unit(lon, lat);
}

// Rotation axis k(alpha) = (-sin alpha, 0, cos alpha) of W1, W2, W3.
inline Vec3 tilted_axis(double alpha) { return {-std::sin(alpha), 0.0, std::cos(alpha)}; }

} // namespace sphsw
