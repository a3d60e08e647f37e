// The weighted polynomial fit of local_polynomial_fit.hpp for eight points
// at once, one per lane (simd_lanes.hpp): the least-squares gradient's fit
// (no constant term: a fit of differences f_j - f_i, the d/dxi and d/deta
// coefficients wanted) and the MLS reconstruction's (with the constant, the
// constant's coefficient wanted). Per point the fit is a small Cholesky
// factorisation and substitutions, chains of dependent operations too short
// to vectorise over one point's ~27 samples; across points every operation
// is a full-width vector operation. Lanes are independent, so each point's
// weights are those of its own samples in their order, whatever batch it
// is in.
//
// The arithmetic differs from LocalPolynomialFit's only in its order: the
// moments sum_k w_k xi^p eta^q are accumulated sample by sample from
// w_k xi^p times eta^q, and the weights are w_k (phi_k . z) instead of
// (w_k phi_k) . z; the two agree to round-off (tests).
#pragma once

#include <array>

#include "solver/approximation/local_polynomial_fit.hpp"
#include "solver/base/simd_lanes.hpp"

namespace sphsw {

template <int Degree, bool WithConstant> class PolynomialFitBatch {
public:
  static_assert(Degree >= 1 && Degree <= 3, "degrees 1 to 3");
  static constexpr int first = WithConstant ? 0 : 1;
  static constexpr int terms = (Degree + 1) * (Degree + 2) / 2 - first;
  // Index of the constant, d/dxi and d/deta terms (LocalPolynomialFit's).
  static constexpr int constant_term() { return 0 - first; }
  static constexpr int xi_term() { return 1 - first; }
  static constexpr int eta_term() { return 2 - first; }
  // Index of the xi^2 and eta^2 terms (degree 2 and up; LocalPolynomialFit's).
  static constexpr int xi_xi_term() { return 3 - first; }
  static constexpr int eta_eta_term() { return 5 - first; }

  // The basis (1,) xi, eta, xi^2, xi eta, eta^2, xi^3, ... (the order of
  // LocalPolynomialFit<Degree, WithConstant>) at one sample of each lane:
  // degree d from degree d - 1, xi times each term, then eta times the last.
  SPHSW_LANES_INLINE static void basis(Lanes xi, Lanes eta, Lanes* phi) {
    if constexpr (WithConstant) phi[0] = broadcast(1.0);
    Lanes* linear = phi + (WithConstant ? 1 : 0);
    linear[0] = xi;
    linear[1] = eta;
    int previous = 0;
    for (int d = 2, start = 2; d <= Degree; ++d) {
      for (int t = 0; t < d; ++t) linear[start + t] = xi * linear[previous + t];
      linear[start + d] = eta * linear[previous + d - 1];
      previous = start;
      start += d + 1;
    }
  }

  // Fits the samples k < samples of every lane (weight zero for a lane's
  // samples beyond its own count: they add exact zeros) and sets ok[l] when
  // lane l's normal matrix is positive definite and its reciprocal condition
  // estimate from the pivots is at least 1e-12 (LocalPolynomialFit's test);
  // then solves for the coefficients of terms c1 and c2 (sample_weights()).
  SPHSW_LANES_INLINE void fit(int samples, const Lanes* xi, const Lanes* eta, const Lanes* w, bool* ok, int c1,
                              int c2) {
    // Moments sum_k w_k xi^p eta^q for lowest <= p + q <= 2 Degree: G(a, b)
    // is the moment of the exponents of terms a and b together.
    constexpr int top = 2 * Degree, lowest = 2 * first;
    Lanes moment[top + 1][top + 1];
    for (int p = 0; p <= top; ++p)
      for (int q = 0; q <= top; ++q) moment[p][q] = Lanes{};
    // Unrolled whole, so that the moments are registers through the sample
    // loop (a loop over q with its bound depending on p kept them in memory,
    // a load and a store per moment and sample).
    for (int k = 0; k < samples; ++k) {
      Lanes w_xi[top + 1], eta_power[top + 1];
      w_xi[0] = w[k];
      eta_power[1] = eta[k];
#pragma GCC unroll 8
      for (int p = 1; p <= top; ++p) w_xi[p] = w_xi[p - 1] * xi[k];
#pragma GCC unroll 8
      for (int q = 2; q <= top; ++q) eta_power[q] = eta_power[q - 1] * eta[k];
#pragma GCC unroll 8
      for (int p = 0; p <= top; ++p)
#pragma GCC unroll 8
        for (int q = p >= lowest ? 0 : lowest - p; q <= top - p; ++q)
          moment[p][q] += q == 0 ? w_xi[p] : w_xi[p] * eta_power[q];
    }
    Lanes G[terms][terms];
    for (int b = 0; b < terms; ++b)
      for (int a = b; a < terms; ++a) G[a][b] = moment[entry_moment[a][b].xi][entry_moment[a][b].eta];
    // G = L L^T, LocalPolynomialFit::factorise() in every lane.
    Lanes smallest = broadcast(1e300), largest = Lanes{};
    LaneMask positive = LaneMask{} - 1;
    for (int j = 0; j < terms; ++j) {
      Lanes d = G[j][j];
      for (int k = 0; k < j; ++k) d -= L_[j][k] * L_[j][k];
      positive &= d > 0;
      smallest = lane_min(smallest, d);
      largest = lane_max(largest, d);
      inverse_pivot_[j] = 1.0 / lane_sqrt(d);
      for (int i = j + 1; i < terms; ++i) {
        Lanes e = G[i][j];
        for (int k = 0; k < j; ++k) e -= L_[i][k] * L_[j][k];
        L_[i][j] = e * inverse_pivot_[j];
      }
    }
    const LaneMask conditioned = smallest > 1e-12 * largest;
    for (int l = 0; l < lane_count; ++l) ok[l] = positive[l] != 0 && conditioned[l] != 0;
    solve(c1, c2);
  }

  // After fit(): z1 = G^-1 e_c1 and z2 = G^-1 e_c2 by forward and back
  // substitution with the factor fit() made, for sample_weights(). fit()
  // ends with it; called again, it gives the weights of two other terms of
  // the same fit (the least-squares Laplacian's, after the gradient's)
  // without a second factorisation.
  SPHSW_LANES_INLINE void solve(int c1, int c2) {
    Lanes y1[terms], y2[terms];
    for (int i = 0; i < terms; ++i) {
      Lanes e1 = broadcast(i == c1 ? 1.0 : 0.0), e2 = broadcast(i == c2 ? 1.0 : 0.0);
      for (int k = 0; k < i; ++k) {
        e1 -= L_[i][k] * y1[k];
        e2 -= L_[i][k] * y2[k];
      }
      y1[i] = e1 * inverse_pivot_[i];
      y2[i] = e2 * inverse_pivot_[i];
    }
    for (int i = terms - 1; i >= 0; --i) {
      Lanes e1 = y1[i], e2 = y2[i];
      for (int k = i + 1; k < terms; ++k) {
        e1 -= L_[k][i] * z1_[k];
        e2 -= L_[k][i] * z2_[k];
      }
      z1_[i] = e1 * inverse_pivot_[i];
      z2_[i] = e2 * inverse_pivot_[i];
    }
  }

  // After fit(): the weights of one sample in the coefficients of terms c1
  // and c2, w (phi . z1) and w (phi . z2).
  SPHSW_LANES_INLINE void sample_weights(Lanes xi, Lanes eta, Lanes w, Lanes& out1, Lanes& out2) const {
    Lanes phi[terms];
    basis(xi, eta, phi);
    Lanes s1 = phi[0] * z1_[0], s2 = phi[0] * z2_[0];
    for (int t = 1; t < terms; ++t) {
      s1 += phi[t] * z1_[t];
      s2 += phi[t] * z2_[t];
    }
    out1 = w * s1;
    out2 = w * s2;
  }

private:
  // The moment that entry G(a, b) of the normal matrix is: the exponents of
  // terms a and b added. A table made at compile time, so that building G
  // is loads (monomial_xi_power() in the loop ran its search per entry and
  // batch: about a tenth of the least-squares pass, perf).
  struct Exponents {
    int xi, eta;
  };
  static constexpr auto entry_moment = [] {
    std::array<std::array<Exponents, terms>, terms> e{};
    for (int a = 0; a < terms; ++a)
      for (int b = 0; b < terms; ++b)
        e[a][b] = {monomial_xi_power(a + first) + monomial_xi_power(b + first),
                   monomial_eta_power(a + first) + monomial_eta_power(b + first)};
    return e;
  }();

  Lanes L_[terms][terms];      // strictly lower part of the Cholesky factor
  Lanes inverse_pivot_[terms]; // 1 / L_jj
  Lanes z1_[terms], z2_[terms];
};

} // namespace sphsw
