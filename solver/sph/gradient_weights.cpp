#include "solver/sph/gradient_weights.hpp"

#include "solver/approximation/local_polynomial_fit.hpp"
#include "solver/approximation/polynomial_fit_batch.hpp"
#include "solver/base/geometry.hpp"
#include "solver/sph/divergence.hpp"
#include "solver/sph/pair_pass.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace sphsw {

using pair_pass_parts::pair_pass_over;
using pair_pass_parts::start_pair_pass;

namespace {

// The Laplacian's weight of a sample from its weights c_xx and c_yy in the
// xi^2 and eta^2 coefficients: lap_s f(0) = f_xx + f_yy (tangent-plane
// coordinates whose metric is I + O(r^2) at the centre: no first-derivative
// term), f_xx = 2 c_xx / H^2 in xi = x / H. For one sample (double) or
// eight (Lanes), the same arithmetic.
template <class T> SPHSW_LANES_INLINE T laplacian_weight(T along_xi_xi, T along_eta_eta, double two_over_H2) {
  return (along_xi_xi + along_eta_eta) * two_over_H2;
}

// One particle's fit by LocalPolynomialFit, from degree 'degree' down until
// one is determined (zero weights if none is): the particles whose batched
// fit failed. With 'laplacian' also its Laplacian weights, from the same
// fit if it is of degree 2 or more, else zeros (a linear fit has no second
// derivatives: no diffusion at that particle).
void fit_one_particle(const Particles& p, std::size_t i, double radius, double smoothing_length, int degree,
                      PairGeometry& g, FitWorkspace& workspace, bool laplacian) {
  const double inv_a = 1.0 / radius, inv_s = radius / smoothing_length, inv_H = 1.0 / smoothing_length;
  const double two_over_H2 = 2.0 * inv_H * inv_H;
  const TangentFrame frame(Eigen::Vector3d(p.x[i], p.y[i], p.z[i]) * inv_a);
  const std::size_t begin = g.start[i], end = g.start[i + 1];
  std::vector<double> xi(end - begin), eta(end - begin), along_e1(end - begin), along_e2(end - begin);
  std::vector<double> along_xi_xi(laplacian ? end - begin : 0), along_eta_eta(laplacian ? end - begin : 0);
  bool second_derivatives = false;
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t j = g.index[k];
    const Eigen::Vector3d d = Eigen::Vector3d(p.x[j], p.y[j], p.z[j]) * inv_a - frame.n;
    xi[k - begin] = d.dot(frame.e1) * inv_s;
    eta[k - begin] = d.dot(frame.e2) * inv_s;
  }
  for (int order = degree; order >= 1; --order) {
    const bool solved = with_polynomial_fit<false>(order, workspace, [&](auto fit) {
      if (!fit.fit(end - begin, xi.data(), eta.data(), &g.w[begin])) return false;
      fit.sample_weights(fit.xi_term(), along_e1.data(), fit.eta_term(), along_e2.data());
      if constexpr (decltype(fit)::terms >= 5) {
        if (laplacian) {
          fit.sample_weights(fit.xi_xi_term(), along_xi_xi.data(), fit.eta_eta_term(), along_eta_eta.data());
          second_derivatives = true;
        }
      }
      return true;
    });
    if (!solved) {
      ++g.fit_fallbacks;
      continue;
    }
    for (std::size_t k = begin; k < end; ++k) {
      const double c1 = along_e1[k - begin] * inv_H, c2 = along_e2[k - begin] * inv_H;
      g.gx[k] = c1 * frame.e1.x() + c2 * frame.e2.x();
      g.gy[k] = c1 * frame.e1.y() + c2 * frame.e2.y();
      g.gz[k] = c1 * frame.e1.z() + c2 * frame.e2.z();
    }
    if (laplacian)
      for (std::size_t k = begin; k < end; ++k)
        g.lap[k] = second_derivatives
                       ? laplacian_weight(along_xi_xi[k - begin], along_eta_eta[k - begin], two_over_H2)
                       : 0.0;
    return;
  }
  for (auto* weights : {&g.gx, &g.gy, &g.gz})
    std::fill(weights->begin() + static_cast<std::ptrdiff_t>(begin),
              weights->begin() + static_cast<std::ptrdiff_t>(end), 0.0);
  if (laplacian)
    std::fill(g.lap.begin() + static_cast<std::ptrdiff_t>(begin), g.lap.begin() + static_cast<std::ptrdiff_t>(end),
              0.0);
}

// The fits of 'Degree' for owned particles begin .. end - 1, eight at a
// time (polynomial_fit_batch.hpp); the particles whose fit is not
// determined are added to 'undetermined' for fall_back(). With 'laplacian'
// (Degree 2 or 3) the Laplacian weights too, from the same factorisation
// solved again for the xi^2 and eta^2 terms.
template <int Degree>
void batched_gradient_weights(const Particles& p, double radius, double smoothing_length, PairGeometry& g,
                              std::vector<std::size_t>& undetermined, std::size_t begin, std::size_t end,
                              bool laplacian) {
  const double inv_a = 1.0 / radius, inv_s = radius / smoothing_length, inv_H = 1.0 / smoothing_length;
  const double two_over_H2 = 2.0 * inv_H * inv_H;
  // Per batch: the neighbours' positions and weights gathered lane by lane
  // into memory (a lane's pairs are contiguous), then everything else on
  // whole Lanes, then the weights scattered back lane by lane. Filling a
  // vector one lane at a time in registers stalls on every lane (narrow
  // stores forwarded to a wide load); in memory the loads come later.
  LaneArray xj, yj, zj, xi, eta, w, gx, gy, gz;
  for (std::size_t first = begin; first < end; first += lane_count) {
    // Lane l is particle first + l; lanes past the last particle have no
    // samples (their fit fails and is ignored).
    std::size_t start[lane_count], count[lane_count];
    alignas(64) double frame[9][lane_count] = {};
    std::size_t samples = 0;
    for (int l = 0; l < lane_count; ++l) {
      const std::size_t i = first + static_cast<std::size_t>(l);
      start[l] = i < end ? g.start[i] : 0;
      count[l] = i < end ? g.start[i + 1] - g.start[i] : 0;
      samples = std::max(samples, count[l]);
      if (i >= end) continue;
      const TangentFrame f(Eigen::Vector3d(p.x[i], p.y[i], p.z[i]) * inv_a);
      const double values[9] = {f.n.x(), f.n.y(), f.n.z(), f.e1.x(), f.e1.y(), f.e1.z(), f.e2.x(), f.e2.y(), f.e2.z()};
      for (int c = 0; c < 9; ++c) frame[c][l] = values[c];
    }
    Lanes axes[9];
    for (int c = 0; c < 9; ++c) std::memcpy(&axes[c], frame[c], sizeof(Lanes));
    const Lanes &nx = axes[0], &ny = axes[1], &nz = axes[2], &e1x = axes[3], &e1y = axes[4], &e1z = axes[5],
                &e2x = axes[6], &e2y = axes[7], &e2z = axes[8];
    for (LaneArray* array : {&xj, &yj, &zj, &xi, &eta, &w, &gx, &gy, &gz}) array->resize(samples);
    for (int l = 0; l < lane_count; ++l) {
      // A lane's samples beyond its count: the particle itself (tangent
      // coordinates zero) with weight zero.
      for (std::size_t k = 0; k < count[l]; ++k) {
        const std::size_t j = g.index[start[l] + k];
        xj[k][l] = p.x[j] * inv_a, yj[k][l] = p.y[j] * inv_a, zj[k][l] = p.z[j] * inv_a;
        w[k][l] = g.w[start[l] + k];
      }
      for (std::size_t k = count[l]; k < samples; ++k) {
        xj[k][l] = frame[0][l], yj[k][l] = frame[1][l], zj[k][l] = frame[2][l];
        w[k][l] = 0.0;
      }
    }
    for (std::size_t k = 0; k < samples; ++k) {
      const Lanes dx = xj[k] - nx, dy = yj[k] - ny, dz = zj[k] - nz;
      xi[k] = (dx * e1x + dy * e1y + dz * e1z) * inv_s;
      eta[k] = (dx * e2x + dy * e2y + dz * e2z) * inv_s;
    }
    PolynomialFitBatch<Degree, false> fit;
    bool ok[lane_count];
    fit.fit(static_cast<int>(samples), xi.data(), eta.data(), w.data(), ok, fit.xi_term(), fit.eta_term());
    // Fewer samples than terms: singular however the pivots round.
    for (int l = 0; l < lane_count; ++l) ok[l] = ok[l] && count[l] >= static_cast<std::size_t>(fit.terms);
    for (std::size_t k = 0; k < samples; ++k) {
      Lanes along_xi, along_eta;
      fit.sample_weights(xi[k], eta[k], w[k], along_xi, along_eta);
      along_xi *= inv_H;
      along_eta *= inv_H;
      gx[k] = along_xi * e1x + along_eta * e2x;
      gy[k] = along_xi * e1y + along_eta * e2y;
      gz[k] = along_xi * e1z + along_eta * e2z;
    }
    for (int l = 0; l < lane_count; ++l) {
      if (!ok[l]) continue;
      for (std::size_t k = 0; k < count[l]; ++k) {
        g.gx[start[l] + k] = gx[k][l];
        g.gy[start[l] + k] = gy[k][l];
        g.gz[start[l] + k] = gz[k][l];
      }
    }
    if constexpr (Degree >= 2) {
      if (laplacian) {
        // gx is free again: it holds the Laplacian weights until scattered.
        fit.solve(fit.xi_xi_term(), fit.eta_eta_term());
        for (std::size_t k = 0; k < samples; ++k) {
          Lanes along_xi_xi, along_eta_eta;
          fit.sample_weights(xi[k], eta[k], w[k], along_xi_xi, along_eta_eta);
          gx[k] = laplacian_weight(along_xi_xi, along_eta_eta, two_over_H2);
        }
        for (int l = 0; l < lane_count; ++l) {
          if (!ok[l]) continue;
          for (std::size_t k = 0; k < count[l]; ++k) g.lap[start[l] + k] = gx[k][l];
        }
      }
    }
    for (int l = 0; l < lane_count; ++l)
      if (first + static_cast<std::size_t>(l) < end && !ok[l]) undetermined.push_back(first + l);
  }
}

// batched_gradient_weights<Degree> for a run-time degree (check_gradient_degree()).
inline void batched_gradient_weights_of(int degree, const Particles& p, double radius, double smoothing_length,
                                        PairGeometry& g, std::vector<std::size_t>& undetermined, std::size_t begin,
                                        std::size_t end, bool laplacian) {
  if (degree == 1) batched_gradient_weights<1>(p, radius, smoothing_length, g, undetermined, begin, end, laplacian);
  if (degree == 2) batched_gradient_weights<2>(p, radius, smoothing_length, g, undetermined, begin, end, laplacian);
  if (degree == 3) batched_gradient_weights<3>(p, radius, smoothing_length, g, undetermined, begin, end, laplacian);
}

void check_gradient_degree(int degree, bool laplacian) {
  if (degree < 1 || degree > 3) throw std::invalid_argument("least-squares gradient: the degree must be 1, 2 or 3");
  if (laplacian && degree < 2)
    throw std::invalid_argument("least-squares Laplacian: the degree must be 2 or 3 (a linear fit has no second "
                                "derivatives)");
}

// The particles whose batched fit was not determined: fitted one by one,
// from the requested degree down to the highest one the neighbourhood
// supports.
void fall_back(const Particles& p, double radius, double smoothing_length, int degree, PairGeometry& g,
               const std::vector<std::size_t>& undetermined, bool laplacian) {
  FitWorkspace workspace;
  for (std::size_t i : undetermined) {
    ++g.fit_fallbacks;
    fit_one_particle(p, i, radius, smoothing_length, degree - 1, g, workspace, laplacian);
  }
}

// Owned particles per chunk of pair_and_gradient_weights(): a multiple of
// the batch, its pairs (about 27 each, 36 bytes with their weights) well
// inside the 1 MB second-level cache.
constexpr std::size_t weights_chunk = 32 * lane_count;

} // namespace

void least_squares_gradient_weights(const Particles& p, double radius, double smoothing_length, int degree,
                                    PairGeometry& g, InstructionSet set, bool laplacian) {
  const std::size_t pairs = g.pairs();
  check_gradient_degree(degree, laplacian);
  // Every entry is written below (a fit's weights or, where no degree is
  // determined, zeros).
  g.gx.resize(pairs);
  g.gy.resize(pairs);
  g.gz.resize(pairs);
  if (laplacian) g.lap.resize(pairs);
  else g.lap.clear();
  g.fit_fallbacks = 0;
  std::vector<std::size_t> undetermined;
  with_instruction_set(set, [&] {
    batched_gradient_weights_of(degree, p, radius, smoothing_length, g, undetermined, 0, p.owned, laplacian);
  });
  fall_back(p, radius, smoothing_length, degree, g, undetermined, laplacian);
}

void pair_and_gradient_weights(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                               double radius, double smoothing_length, int degree, PairGeometry& g,
                               std::vector<double>* divergence, bool laplacian) {
  if (divergence) divergence->resize(p.owned);
  check_gradient_degree(degree, laplacian);
  start_pair_pass<false>(p, list, g, nullptr);
  for (auto* weights : {&g.gx, &g.gy, &g.gz}) {
    weights->clear();
    weights->reserve(list.pairs());
  }
  g.lap.clear();
  if (laplacian) g.lap.reserve(list.pairs());
  g.fit_fallbacks = 0;
  std::vector<std::size_t> undetermined;
  with_instruction_set(instruction_set_in_use(), [&] {
    for (std::size_t begin = 0; begin < p.owned; begin += weights_chunk) {
      const std::size_t end = std::min(p.owned, begin + weights_chunk);
      pair_pass_over<false>(p, list, kernel, radius, g, nullptr, begin, end);
      // Every entry is written: a fit's weights, or fall_back()'s.
      for (auto* weights : {&g.gx, &g.gy, &g.gz}) weights->resize(g.pairs());
      if (laplacian) g.lap.resize(g.pairs());
      batched_gradient_weights_of(degree, p, radius, smoothing_length, g, undetermined, begin, end, laplacian);
      if (divergence) surface_divergence_over(p, g, begin, end, divergence->data());
    }
  });
  fall_back(p, radius, smoothing_length, degree, g, undetermined, laplacian);
  if (divergence)
    for (std::size_t i : undetermined) surface_divergence_over(p, g, i, i + 1, divergence->data());
}

void least_squares_gradient_weights(const Particles& p, double radius, double smoothing_length, int degree,
                                    PairGeometry& g, bool laplacian) {
  least_squares_gradient_weights(p, radius, smoothing_length, degree, g, instruction_set_in_use(), laplacian);
}

} // namespace sphsw
