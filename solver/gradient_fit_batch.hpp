// The least-squares gradient fit of local_polynomial_fit.hpp (no constant
// term: a fit of differences f_j - f_i) for eight particles at once, one per
// lane (simd_lanes.hpp). The per-particle fit is a 9 x 9 Cholesky
// factorisation and two substitutions, chains of dependent operations too
// short to vectorise over one particle's ~27 samples; across particles
// every operation is a full-width vector operation. Lanes are independent,
// so each particle's weights are those of its own samples in their order,
// whatever batch it is in.
//
// The arithmetic differs from LocalPolynomialFit's only in its order: the
// moments sum_k w_k xi^p eta^q are accumulated sample by sample from
// w_k xi^p times eta^q, and the weights are w_k (phi_k . z) instead of
// (w_k phi_k) . z; the two agree to round-off (tests).
#pragma once

#include "solver/simd_lanes.hpp"

namespace sphsw {

template <int Degree> class GradientFitBatch {
public:
  static_assert(Degree >= 1 && Degree <= 3, "degrees 1 to 3");
  static constexpr int terms = (Degree + 1) * (Degree + 2) / 2 - 1;

  // The basis xi, eta, xi^2, xi eta, eta^2, xi^3, ... (the order of
  // LocalPolynomialFit<Degree, false>) at one sample of each lane: degree d
  // from degree d - 1, xi times each term, then eta times the last.
  SPHSW_LANES_INLINE static void basis(Lanes xi, Lanes eta, Lanes* phi) {
    phi[0] = xi;
    phi[1] = eta;
    int previous = 0;
    for (int d = 2, first = 2; d <= Degree; ++d) {
      for (int t = 0; t < d; ++t) phi[first + t] = xi * phi[previous + t];
      phi[first + d] = eta * phi[previous + d - 1];
      previous = first;
      first += d + 1;
    }
  }

  // Fits the samples k < samples of every lane (weight zero for a lane's
  // samples beyond its own count: they add exact zeros) and sets ok[l] when
  // lane l's normal matrix is positive definite and its reciprocal condition
  // estimate from the pivots is at least 1e-12 (LocalPolynomialFit's test).
  SPHSW_LANES_INLINE void fit(int samples, const Lanes* xi, const Lanes* eta, const Lanes* w, bool* ok) {
    // Moments sum_k w_k xi^p eta^q for 2 <= p + q <= 2 Degree: G(a, b) is the
    // moment of the exponents of terms a and b together.
    constexpr int top = 2 * Degree;
    Lanes moment[top + 1][top + 1];
    for (int p = 0; p <= top; ++p)
      for (int q = 0; q <= top; ++q) moment[p][q] = Lanes{};
    for (int k = 0; k < samples; ++k) {
      Lanes w_xi[top + 1], eta_power[top + 1];
      w_xi[0] = w[k];
      eta_power[1] = eta[k];
      for (int p = 1; p <= top; ++p) w_xi[p] = w_xi[p - 1] * xi[k];
      for (int q = 2; q <= top; ++q) eta_power[q] = eta_power[q - 1] * eta[k];
      for (int p = 0; p <= top; ++p)
        for (int q = p == 0 ? 2 : (p == 1 ? 1 : 0); q <= top - p; ++q)
          moment[p][q] += q == 0 ? w_xi[p] : w_xi[p] * eta_power[q];
    }
    Lanes G[terms][terms];
    for (int b = 0; b < terms; ++b)
      for (int a = b; a < terms; ++a) G[a][b] = moment[xi_power(a) + xi_power(b)][eta_power_of(a) + eta_power_of(b)];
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
    // z_xi = G^-1 e_xi and z_eta = G^-1 e_eta: forward and back substitution.
    Lanes y_xi[terms], y_eta[terms];
    for (int i = 0; i < terms; ++i) {
      Lanes e_xi = broadcast(i == 0 ? 1.0 : 0.0), e_eta = broadcast(i == 1 ? 1.0 : 0.0);
      for (int k = 0; k < i; ++k) {
        e_xi -= L_[i][k] * y_xi[k];
        e_eta -= L_[i][k] * y_eta[k];
      }
      y_xi[i] = e_xi * inverse_pivot_[i];
      y_eta[i] = e_eta * inverse_pivot_[i];
    }
    for (int i = terms - 1; i >= 0; --i) {
      Lanes e_xi = y_xi[i], e_eta = y_eta[i];
      for (int k = i + 1; k < terms; ++k) {
        e_xi -= L_[k][i] * z_xi_[k];
        e_eta -= L_[k][i] * z_eta_[k];
      }
      z_xi_[i] = e_xi * inverse_pivot_[i];
      z_eta_[i] = e_eta * inverse_pivot_[i];
    }
  }

  // After fit(): the weights of one sample in the d/dxi and d/deta
  // coefficients, w (phi . z_xi) and w (phi . z_eta).
  SPHSW_LANES_INLINE void sample_weights(Lanes xi, Lanes eta, Lanes w, Lanes& along_xi, Lanes& along_eta) const {
    Lanes phi[terms];
    basis(xi, eta, phi);
    Lanes s_xi = phi[0] * z_xi_[0], s_eta = phi[0] * z_eta_[0];
    for (int t = 1; t < terms; ++t) {
      s_xi += phi[t] * z_xi_[t];
      s_eta += phi[t] * z_eta_[t];
    }
    along_xi = w * s_xi;
    along_eta = w * s_eta;
  }

private:
  // Exponents of xi and eta of basis term t (term 0 is xi).
  static constexpr int xi_power(int t) {
    int d = 0;
    while ((d + 1) * (d + 2) / 2 <= t + 1) ++d;
    return d - (t + 1 - d * (d + 1) / 2);
  }
  static constexpr int eta_power_of(int t) {
    int d = 0;
    while ((d + 1) * (d + 2) / 2 <= t + 1) ++d;
    return t + 1 - d * (d + 1) / 2;
  }

  Lanes L_[terms][terms];         // strictly lower part of the Cholesky factor
  Lanes inverse_pivot_[terms];    // 1 / L_jj
  Lanes z_xi_[terms], z_eta_[terms];
};

} // namespace sphsw
