// The weights of the MLS fit's constant term (the fitted value at the
// query) for up to eight neighbourhoods at once: the one fit of
// MlsReconstruction (queries anywhere, neighbours from its grid search) and
// of twice_at_particles() (queries at the particles, neighbours from the
// pair geometry). Inline, so that it runs on the instruction set of the
// loop that calls it (instruction_set.hpp).
#pragma once

#include "solver/approximation/local_polynomial_fit.hpp"
#include "solver/approximation/polynomial_fit_batch.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace sphsw {

// A query's particles with positive weight W(r_qj), in the order the fit
// sums them, and their tangent-plane coordinates at the query in units of H.
struct MlsNeighbourhood {
  std::vector<std::uint32_t> index;
  std::vector<double> w, xi, eta;
};

// Scratch kept between calls, so that a query allocates nothing.
struct MlsScratch {
  LaneArray xi, eta, w;
  FitWorkspace workspace;
};

namespace mls_detail {

// Eight neighbourhoods' fits at once: the samples transposed into lanes, the
// batched fit, the constant term's weights; ok[l] says whether lane l's fit
// of 'Degree' is determined.
template <int Degree>
SPHSW_LANES_INLINE void batched_constant_weights(const MlsNeighbourhood* h, int lanes, std::vector<double>* weight,
                                                 bool* ok, MlsScratch& scratch) {
  LaneArray &xi = scratch.xi, &eta = scratch.eta, &w = scratch.w;
  std::size_t samples = 0;
  for (int l = 0; l < lanes; ++l) samples = std::max(samples, h[l].index.size());
  xi.resize(samples);
  eta.resize(samples);
  w.resize(samples);
  for (int l = 0; l < lane_count; ++l) {
    const std::size_t n = l < lanes ? h[l].index.size() : 0;
    for (std::size_t k = 0; k < n; ++k) xi[k][l] = h[l].xi[k], eta[k][l] = h[l].eta[k], w[k][l] = h[l].w[k];
    for (std::size_t k = n; k < samples; ++k) xi[k][l] = eta[k][l] = w[k][l] = 0.0;
  }
  PolynomialFitBatch<Degree, true> fit;
  fit.fit(static_cast<int>(samples), xi.data(), eta.data(), w.data(), ok, fit.constant_term(), fit.constant_term());
  for (int l = 0; l < lanes; ++l) {
    // Fewer samples than terms: singular however the pivots round.
    ok[l] = ok[l] && h[l].index.size() >= static_cast<std::size_t>(fit.terms);
    weight[l].resize(h[l].index.size());
  }
  for (std::size_t k = 0; k < samples; ++k) {
    Lanes out, unused;
    fit.sample_weights(xi[k], eta[k], w[k], out, unused);
    for (int l = 0; l < lanes; ++l)
      if (ok[l] && k < h[l].index.size()) weight[l][k] = out[l];
  }
}

// A neighbourhood whose fit of 'degree' is not determined: the next lower
// degrees, then Shepard weights.
inline void fall_back(int degree, const MlsNeighbourhood& h, std::vector<double>& weight, FitWorkspace& workspace) {
  for (int order = degree - 1; order >= 1; --order) {
    const bool solved = with_polynomial_fit<true>(order, workspace, [&](auto fit) {
      if (!fit.fit(h.index.size(), h.xi.data(), h.eta.data(), h.w.data())) return false;
      fit.sample_weights(fit.constant_term(), weight.data());
      return true;
    });
    if (solved) return;
  }
  double total = 0;
  for (double x : h.w) total += x;
  for (std::size_t k = 0; k < h.index.size(); ++k) weight[k] = h.w[k] / total;
}

} // namespace mls_detail

// weight[l][k]: the weight of h[l].index[k] in the value at query l, for
// l < lanes <= lane_count (degree 1-3, the constant in the basis, so the
// weights sum to 1). Returns how many neighbourhoods (not empty) fell back
// below 'degree'.
SPHSW_LANES_INLINE std::size_t mls_constant_weights(int degree, const MlsNeighbourhood* h, int lanes,
                                                    std::vector<double>* weight, MlsScratch& scratch) {
  bool ok[lane_count];
  if (degree == 1) mls_detail::batched_constant_weights<1>(h, lanes, weight, ok, scratch);
  if (degree == 2) mls_detail::batched_constant_weights<2>(h, lanes, weight, ok, scratch);
  if (degree == 3) mls_detail::batched_constant_weights<3>(h, lanes, weight, ok, scratch);
  std::size_t fallbacks = 0;
  for (int l = 0; l < lanes; ++l)
    if (!h[l].index.empty() && !ok[l]) {
      ++fallbacks;
      mls_detail::fall_back(degree, h[l], weight[l], scratch.workspace);
    }
  return fallbacks;
}

} // namespace sphsw
