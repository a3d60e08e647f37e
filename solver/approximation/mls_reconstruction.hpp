// Values of a particle field at arbitrary points of the sphere by moving
// least squares (MLS): at a query point q, the weighted least-squares
// polynomial of degree D (1-3) in the tangent-plane coordinates at q
// (local_polynomial_fit.hpp) through the particle values within the kernel
// support, weights W(r_qj), evaluated at q. Exact for polynomials of degree
// D in those coordinates, so the error is O(H^(D+1)) on any regular
// arrangement; the Shepard sum sum_j V_j f_j W_qj / sum_j V_j W_qj it
// replaces is exact for constants only.
//
// Used for the output grid (grid_interpolation.cpp) and the remapping onto
// the reference set (remapping.cpp). A query whose neighbourhood cannot
// carry the degree (too few particles, or on a curve) falls back to the next
// lower degree, then to Shepard weights.
#pragma once

#include "solver/approximation/kernel.hpp"
#include "solver/approximation/local_polynomial_fit.hpp"
#include "solver/approximation/mls_constant_weights.hpp"
#include "solver/neighbours/neighbour_grid.hpp"
#include "solver/particles/particle_arrays.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace sphsw {

class MlsReconstruction {
public:
  // unit_points: the particles' unit position vectors (kept by reference:
  // they must outlive this object).
  MlsReconstruction(const std::vector<Vec3>& unit_points, const SphericalKernel& kernel, double radius,
                    double smoothing_length, int degree);

  // The particles within the support of unit_query and the weight of each
  // in the value there: f(q) = sum_k weight[k] f_{index[k]}. Weights sum to 1
  // (the constant is in the basis). Returns false when no particle is near.
  bool weights(const Vec3& unit_query, std::vector<std::uint32_t>& index, std::vector<double>& weight) const;

  // The same for many queries: visit(q, index, weight) for each queries[q]
  // in order (index empty when no particle is near). Eight queries are
  // fitted at once (polynomial_fit_batch.hpp); the weights are each query's
  // own, whatever the others.
  using WeightsVisitor =
      std::function<void(std::size_t, const std::vector<std::uint32_t>&, const std::vector<double>&)>;
  void weights_at(const std::vector<Vec3>& unit_queries, const WeightsVisitor& visit) const;

  // A query's particles with positive weight W(r_qj), in the search's order,
  // and their tangent-plane coordinates in units of H.
  using Neighbourhood = MlsNeighbourhood;

  // Tukey's twicing of fields known at the particles: each f_j becomes
  // 2 f_j - (S f)_j, S this fit evaluated at the particles themselves. The
  // fit's smoothing bias S f - f, estimated where f is known, is so taken
  // out of what the fit then reconstructs elsewhere (sph_scheme.hpp,
  // RemapInterpolation::twicing). One set of weights per particle serves
  // every field; each field has one value per particle. With 'only', just
  // the particles j with only[j] != 0 are twiced (the values elsewhere are
  // left as they were): a remap of part of the set reads no others.
  void twice(const std::vector<std::vector<double>*>& fields, const std::vector<char>* only = nullptr) const;

  // Sets mark[j] = 1 for every particle that weights(unit_query, ...) can
  // read (those within the support; mark has one entry per particle).
  void mark_support(const Vec3& unit_query, std::vector<char>& mark) const;

  // Queries that fell back below the requested degree.
  std::size_t fallbacks() const { return fallbacks_; }

private:
  const std::vector<Vec3>& points_;
  const SphericalKernel& kernel_;
  double radius_, smoothing_length_;
  int degree_;
  NeighbourGrid search_;
  mutable std::size_t fallbacks_ = 0;
  // Per-query storage, kept so that a query allocates nothing (the output
  // grid and every remap make one query per point).
  void candidates(const Vec3& unit_query, Neighbourhood& out) const;

  mutable std::vector<double> arc_, offset_x_, offset_y_, offset_z_;
  mutable std::vector<std::uint32_t> candidate_;
};

} // namespace sphsw
