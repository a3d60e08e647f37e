// Particle state in contiguous arrays (structure of arrays), so that the
// pair loops stream through memory and vectorise.
//
// The first 'owned' entries are the particles this process advances; ghost
// copies of other processes' particles follow them. Pair loops run over
// owned particles and read neighbours from all entries, so a domain
// decomposition only has to fill in ghosts (issue 6).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sphsw {

using Vec3 = Eigen::Vector3d;

struct Particles {
  std::vector<std::int64_t> id; // global id, fixed for the whole run
  std::vector<double> x, y, z;  // position on the sphere [m]
  std::vector<double> u, v, w;  // Cartesian velocity, tangent [m/s]
  std::vector<double> m;        // constant volume of the fluid column [m^3]
  std::vector<double> h;        // summation depth [m]
  std::size_t owned = 0;

  std::size_t size() const { return id.size(); }
  void resize(std::size_t n) {
    id.resize(n);
    for (auto* a : {&x, &y, &z, &u, &v, &w, &m, &h}) a->resize(n);
  }
  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Vec3 velocity(std::size_t i) const { return {u[i], v[i], w[i]}; }
  void set_position(std::size_t i, const Vec3& X) { x[i] = X.x(); y[i] = X.y(); z[i] = X.z(); }
  void set_velocity(std::size_t i, const Vec3& U) { u[i] = U.x(); v[i] = U.y(); w[i] = U.z(); }

  // Reorders every array by 'order' (new position k holds old order[k]).
  void permute(const std::vector<std::size_t>& order);
};

} // namespace sphsw
