#include "solver/point_sets/quasi_uniform_points.hpp"

#include "solver/base/geometry.hpp"
#include "solver/neighbours/neighbour_grid.hpp"
#include "solver/parallel/reproducible_sum.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>

namespace sphsw {

bool is_icosahedral_count(std::size_t n, int* refinements) {
  if (n < 12 || (n - 2) % 10 != 0) return false;
  std::size_t m = (n - 2) / 10;
  int k = 0;
  while (m > 1 && m % 4 == 0) {
    m /= 4;
    ++k;
  }
  if (m != 1) return false;
  if (refinements) *refinements = k;
  return true;
}

std::vector<Vec3> icosahedral_points(int refinements) {
  // The icosahedron with vertices at both poles and two rings of five at
  // latitude +-atan(1/2).
  std::vector<Vec3> p;
  p.emplace_back(0, 0, 1);
  const double lat = std::atan(0.5);
  for (int i = 0; i < 5; ++i) {
    const double lon = 2 * std::numbers::pi * i / 5;
    p.emplace_back(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  }
  for (int i = 0; i < 5; ++i) {
    const double lon = 2 * std::numbers::pi * (i + 0.5) / 5;
    p.emplace_back(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), -std::sin(lat));
  }
  p.emplace_back(0, 0, -1);
  std::vector<std::array<int, 3>> faces;
  for (int i = 0; i < 5; ++i) {
    const int a = 1 + i, b = 1 + (i + 1) % 5, c = 6 + i, d = 6 + (i + 1) % 5;
    faces.push_back({0, a, b});
    faces.push_back({a, c, b});
    faces.push_back({b, c, d});
    faces.push_back({c, 11, d});
  }
  for (int level = 0; level < refinements; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int i, int j) {
      const auto key = std::minmax(i, j);
      if (const auto it = midpoint.find(key); it != midpoint.end()) return it->second;
      p.push_back((p[i] + p[j]).normalized());
      return midpoint[key] = static_cast<int>(p.size() - 1);
    };
    std::vector<std::array<int, 3>> refined;
    refined.reserve(faces.size() * 4);
    for (const auto& f : faces) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      refined.push_back({f[0], ab, ca});
      refined.push_back({ab, f[1], bc});
      refined.push_back({ca, bc, f[2]});
      refined.push_back({ab, bc, ca});
    }
    faces = std::move(refined);
  }
  return p;
}

std::vector<Vec3> fibonacci_points(std::size_t n) {
  std::vector<Vec3> p;
  p.reserve(n);
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / static_cast<double>(n);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double lon = golden_angle * static_cast<double>(i);
    p.emplace_back(r * std::cos(lon), r * std::sin(lon), z);
  }
  return p;
}

std::vector<Vec3> quasi_uniform_points(std::size_t n, PointSetKind kind) {
  int k = 0;
  const bool ico = is_icosahedral_count(n, &k);
  if (kind == PointSetKind::icosahedral && !ico)
    throw std::invalid_argument("an icosahedral set needs N = 10 * 4^k + 2 particles, got " + std::to_string(n));
  if (ico && kind != PointSetKind::fibonacci) return icosahedral_points(k);
  return fibonacci_points(n);
}

namespace {
// SplitMix64 (Steele, Lea & Flood 2014): a fixed, portable 64-bit mix.
std::uint64_t split_mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
} // namespace

std::vector<Vec3> jittered_points(std::vector<Vec3> points, double fraction, std::uint64_t seed) {
  if (fraction == 0.0 || points.empty()) return points;
  const double step = fraction * std::sqrt(4 * std::numbers::pi / static_cast<double>(points.size()));
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Vec3 q = points[k];
    // A tangent basis (e1, e2) at q; the axis least aligned with q avoids
    // the degenerate cross product at the poles.
    const Vec3 axis = std::abs(q.z()) < 0.9 ? Vec3(0, 0, 1) : Vec3(1, 0, 0);
    const Vec3 e1 = axis.cross(q).normalized();
    const Vec3 e2 = q.cross(e1);
    // The top 53 bits as a uniform double in [0, 1).
    const double u = static_cast<double>(split_mix(split_mix(seed) ^ k) >> 11) * 0x1.0p-53;
    const double theta = 2 * std::numbers::pi * u;
    const Vec3 d = std::cos(theta) * e1 + std::sin(theta) * e2;
    // Along the great circle through q in direction d, by the angle 'step'.
    points[k] = (std::cos(step) * q + std::sin(step) * d).normalized();
  }
  return points;
}

std::vector<Vec3> initial_points(std::size_t n, PointSetKind kind, double jitter, std::uint64_t seed) {
  return jittered_points(quasi_uniform_points(n, kind), jitter, seed);
}

PointSetQuality point_set_quality(const std::vector<Vec3>& points, MPI_Comm comm) {
  PointSetQuality q;
  if (points.size() < 2) return q;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  // This rank's share of the points (any split gives the same figures:
  // exact minima and maxima, a reproducible sum).
  const std::size_t n = points.size();
  const std::size_t first = n * static_cast<std::size_t>(rank) / static_cast<std::size_t>(ranks);
  const std::size_t last = n * static_cast<std::size_t>(rank + 1) / static_cast<std::size_t>(ranks);
  // Search radius a few mean spacings; grows until every point has a
  // neighbour. The nearest is found by the chord (monotone in the angle)
  // and only its angle is computed.
  double radius = 3.0 * std::sqrt(4 * std::numbers::pi / static_cast<double>(n));
  std::vector<double> nearest(last - first, std::numeric_limits<double>::infinity());
  for (;;) {
    const NeighbourGrid grid(points, std::min(radius, std::numbers::pi));
    int all = 1;
    for (std::size_t i = first; i < last; ++i) {
      double closest = std::numeric_limits<double>::infinity();
      std::size_t at = i;
      grid.for_each_within(points[i], radius, [&](std::size_t j) {
        const double c = (points[i] - points[j]).squaredNorm();
        if (j != i && c < closest) {
          closest = c;
          at = j;
        }
      });
      if (at != i) nearest[i - first] = central_angle(points[i], points[at]);
      all = all && std::isfinite(nearest[i - first]);
    }
    MPI_Allreduce(MPI_IN_PLACE, &all, 1, MPI_INT, MPI_LAND, comm);
    if (all || radius >= std::numbers::pi) break;
    radius *= 2;
  }
  double extremes[2] = {-std::numeric_limits<double>::infinity(), 0}; // -min, max
  for (double d : nearest) {
    extremes[0] = std::max(extremes[0], -d);
    extremes[1] = std::max(extremes[1], d);
  }
  MPI_Allreduce(MPI_IN_PLACE, extremes, 2, MPI_DOUBLE, MPI_MAX, comm);
  q.min_nearest = -extremes[0];
  q.max_nearest = extremes[1];
  q.mean_nearest = reproducible_sums({nearest}, comm)[0] / static_cast<double>(n);
  return q;
}

} // namespace sphsw
