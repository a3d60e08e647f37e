// Quasi-uniform point sets on the unit sphere.
#pragma once

#include <mpi.h>

#include "solver/base/names.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace sphsw {

using Vec3 = Eigen::Vector3d;

enum class PointSetKind { automatic, icosahedral, fibonacci };

inline const Names<PointSetKind> point_set_kinds{"particle set", {{PointSetKind::automatic, "auto"},
                                                                 {PointSetKind::icosahedral, "icosahedral"},
                                                                 {PointSetKind::fibonacci, "fibonacci"}}};

// Vertices of the icosahedron refined k times by edge bisection and projected
// to the sphere: N = 10 * 4^k + 2 points, one at each pole.
std::vector<Vec3> icosahedral_points(int refinements);

// Fibonacci (golden-angle) lattice of N points, offset by half a step in
// latitude so no point sits on a pole.
std::vector<Vec3> fibonacci_points(std::size_t n);

// Icosahedral when N = 10 * 4^k + 2 (or when asked), Fibonacci otherwise.
std::vector<Vec3> quasi_uniform_points(std::size_t n, PointSetKind kind);

// A disordered set (sphsw run --jitter): point k moved along the sphere by
// exactly 'fraction' mean spacings, sqrt(4 pi / N) radians, in a direction
// drawn from (seed, k) by SplitMix64 alone (no <random> distribution, whose
// output differs between standard libraries), so the set is the same on
// every machine, compiler and rank count. fraction = 0 returns the set
// unchanged.
std::vector<Vec3> jittered_points(std::vector<Vec3> points, double fraction, std::uint64_t seed);

// The set a run starts from and remaps onto: the quasi-uniform set, jittered.
std::vector<Vec3> initial_points(std::size_t n, PointSetKind kind, double jitter, std::uint64_t seed);

// Whether N = 10 * 4^k + 2 for some k >= 0.
bool is_icosahedral_count(std::size_t n, int* refinements = nullptr);

// Quality figure: nearest-neighbour central angles, min over mean (1 for a
// perfectly uniform set; icosahedral sets are about 0.8, Fibonacci about 0.9).
struct PointSetQuality {
  double min_nearest = 0, mean_nearest = 0, max_nearest = 0; // radians
  double ratio() const { return min_nearest / mean_nearest; }
};
// Collective over comm: each rank measures its share of the points, and
// every rank returns the whole set's figures (the same bits at any rank count).
PointSetQuality point_set_quality(const std::vector<Vec3>& unit_points, MPI_Comm comm = MPI_COMM_SELF);

} // namespace sphsw
