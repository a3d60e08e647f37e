// Weighted least-squares fit of a polynomial in the tangent-plane
// coordinates of a point of the sphere: the building block of the
// least-squares gradient (solver/sph/gradient_weights.cpp) and of the moving-least-
// squares reconstruction (mls_reconstruction.cpp).
//
// At the unit vector n with an orthonormal tangent frame (e1, e2), a point m
// of the sphere has the coordinates (xi, eta) = ((m - n) . e1, (m - n) . e2) / s
// of its orthogonal projection on the tangent plane, scaled by a length s
// (the smoothing length over the radius, so that they are O(1) and the
// normal matrix well conditioned). The inverse of the projection is smooth
// near n and its differential there is the identity on the tangent plane,
// so a smooth field f of the sphere is a smooth function of (xi, eta):
// fitting it by a polynomial of degree D in the least-squares sense with the
// kernel weights W(r_ij) gives f(n) with an error O(s^(D+1)) and its
// surface gradient at n, (df/dxi e1 + df/deta e2) / s, with an error O(s^D),
// for any particle arrangement whose normal matrix is regular (the
// consistency of MLS/RKPM: Liu, Li & Belytschko 1997; Quinlan et al. 2006
// for why a zeroth-order-inconsistent SPH sum instead keeps an error that
// does not shrink at a fixed neighbour count).
//
// Monomials xi^a eta^b with a + b <= D in the order 1, xi, eta, xi^2, xi eta,
// eta^2, xi^3, ...; 'with_constant' false drops the 1 (a fit of differences
// f_j - f_i, which vanish at n).
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace sphsw {

struct TangentFrame {
  Eigen::Vector3d n, e1, e2;
  explicit TangentFrame(const Eigen::Vector3d& unit_normal) : n(unit_normal) {
    // e1 along the axis least aligned with n: never degenerate.
    const Eigen::Vector3d axis = std::abs(n.x()) < 0.6 ? Eigen::Vector3d::UnitX()
                                 : std::abs(n.y()) < 0.6 ? Eigen::Vector3d::UnitY()
                                                         : Eigen::Vector3d::UnitZ();
    e1 = (axis - axis.dot(n) * n).normalized();
    e2 = n.cross(e1);
  }
};

// Exponents of xi and of eta of monomial m of the order 1, xi, eta, xi^2,
// xi eta, eta^2, xi^3, ... (m = 0 the constant): what a basis term is, for
// the fits here and in polynomial_fit_batch.hpp.
constexpr int monomial_degree(int m) {
  int d = 0;
  while ((d + 1) * (d + 2) / 2 <= m) ++d;
  return d;
}
constexpr int monomial_eta_power(int m) {
  const int d = monomial_degree(m);
  return m - d * (d + 1) / 2;
}
constexpr int monomial_xi_power(int m) { return monomial_degree(m) - monomial_eta_power(m); }

// Storage that fits borrow for their sample matrices: the caller keeps one
// across the fits of a loop, so that a fit per particle allocates nothing.
struct FitWorkspace {
  std::vector<double> basis, weighted;
};

// The fit of one degree and basis over a batch of samples, its sizes in the
// number of terms fixed at compile time. The normal matrix is the product
// P^T (W P) of the sample matrix P (a row of basis values per sample) and
// the weighted one: dense products over contiguous columns, so that they
// vectorise (the least-squares gradient makes one fit per particle and
// step; sample by sample, with runtime-sized matrices, it was the solver's
// largest cost: docs/measurements/performance.md).
template <int Degree, bool WithConstant> class LocalPolynomialFit {
public:
  static_assert(Degree >= 1 && Degree <= 3, "degrees 1 to 3");
  static constexpr int first = WithConstant ? 0 : 1;
  static constexpr int terms = (Degree + 1) * (Degree + 2) / 2 - first;
  using Matrix = Eigen::Matrix<double, terms, terms>;
  using SampleMatrix = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, terms>>;

  explicit LocalPolynomialFit(FitWorkspace& workspace) : workspace_(workspace) {}

  // Fits the n samples (xi_k, eta_k) with weights w_k: forms and factorises
  // the normal matrix. False if it is singular or too badly conditioned for
  // the coefficients to mean anything (fewer samples than terms, or samples
  // on a curve of the degree's polynomials).
  bool fit(std::size_t n, const double* xi, const double* eta, const double* w) {
    samples_ = n;
    if (n < static_cast<std::size_t>(terms)) return false;
    workspace_.basis.resize(n * terms);
    workspace_.weighted.resize(n * terms);
    SampleMatrix P = basis_matrix(), WP = weighted_matrix();
    // Column by column, over all samples at once (vectorised): degree d
    // from degree d - 1, xi times each term, then eta times the last.
    const Eigen::Map<const Eigen::ArrayXd> X(xi, static_cast<Eigen::Index>(n)), Y(eta, static_cast<Eigen::Index>(n));
    auto column = [&](int t) { return P.col(t - first).array(); };
    if constexpr (WithConstant) P.col(0).setOnes();
    column(1) = X;
    column(2) = Y;
    if constexpr (Degree >= 2) {
      column(3) = X * X;
      column(4) = X * Y;
      column(5) = Y * Y;
    }
    if constexpr (Degree >= 3) {
      column(6) = X * column(3);
      column(7) = X * column(4);
      column(8) = X * column(5);
      column(9) = Y * column(5);
    }
    WP = P.array().colwise() * Eigen::Map<const Eigen::ArrayXd>(w, static_cast<Eigen::Index>(n));
    // G = P^T (W P) holds only the weighted moments sum_k w_k xi^p eta^q,
    // G(a, b) that of the exponents of term a plus those of term b: each
    // distinct moment is one dot product over the samples (25 for the 45
    // entries of the cubic fit's lower triangle, 15 for the 21 of the
    // quadratic one with its constant), then copied to its entries.
    double moment[moments.count];
    for (int m = 0; m < moments.count; ++m)
      moment[m] = P.col(moments.column[m]).dot(WP.col(moments.weighted_column[m]));
    Matrix G;
    for (int b = 0; b < terms; ++b)
      for (int a = b; a < terms; ++a) G(a, b) = moment[moments.of_entry[a][b]];
    return factorise(G);
  }

  // The weight of each sample in the coefficient of basis term c, after a
  // successful fit(): out_k = w_k phi_k . G^-1 e_c (the coefficient is
  // sum_k out_k f_k).
  void sample_weights(int c, double* out) const {
    double z[terms];
    solve_units(c, c, z, z);
    combine(z, out);
  }

  // The same for two terms at once (their substitutions interleave).
  void sample_weights(int c1, double* out1, int c2, double* out2) const {
    double z1[terms], z2[terms];
    solve_units(c1, c2, z1, z2);
    combine(z1, out1);
    combine(z2, out2);
  }

  // Index of the constant, d/dxi and d/deta terms in this basis.
  static constexpr int constant_term() { return 0 - first; }
  static constexpr int xi_term() { return 1 - first; }
  static constexpr int eta_term() { return 2 - first; }
  // Index of the xi^2 and eta^2 terms (degree 2 and up): half the second
  // derivatives d2f/dxi2 and d2f/deta2 (the least-squares Laplacian).
  static constexpr int xi_xi_term() { return 3 - first; }
  static constexpr int eta_eta_term() { return 5 - first; }

private:
  // The distinct moments of G's lower triangle, each with the first entry
  // (a, b), a >= b in column order, that has it: P column a, W P column b.
  struct MomentTable {
    int count = 0;
    int column[terms * terms] = {}, weighted_column[terms * terms] = {};
    int of_entry[terms][terms] = {};
  };
  static constexpr MomentTable moment_table() {
    MomentTable t;
    int p[terms * terms] = {}, q[terms * terms] = {};
    for (int b = 0; b < terms; ++b)
      for (int a = b; a < terms; ++a) {
        const int pa = monomial_xi_power(a + first) + monomial_xi_power(b + first);
        const int qa = monomial_eta_power(a + first) + monomial_eta_power(b + first);
        int m = 0;
        while (m < t.count && !(p[m] == pa && q[m] == qa)) ++m;
        if (m == t.count) {
          p[m] = pa;
          q[m] = qa;
          t.column[m] = a;
          t.weighted_column[m] = b;
          ++t.count;
        }
        t.of_entry[a][b] = m;
      }
    return t;
  }
  static constexpr MomentTable moments = moment_table();

  // G = L L^T (Cholesky) from G's lower triangle, fixed-size loops that
  // unroll: G is symmetric positive semi-definite by construction, and
  // definite exactly when the fit is determined. False when a pivot is not
  // positive, or when the reciprocal condition estimate from the pivots
  // L_jj^2 is below 1e-12.
  bool factorise(const Matrix& G) {
    double smallest = 1e300, largest = 0;
    for (int j = 0; j < terms; ++j) {
      double d = G(j, j);
      for (int k = 0; k < j; ++k) d -= L_[j][k] * L_[j][k];
      if (!(d > 0)) return false;
      smallest = std::min(smallest, d);
      largest = std::max(largest, d);
      inverse_pivot_[j] = 1.0 / std::sqrt(d);
      for (int i = j + 1; i < terms; ++i) {
        double e = G(i, j);
        for (int k = 0; k < j; ++k) e -= L_[i][k] * L_[j][k];
        L_[i][j] = e * inverse_pivot_[j];
      }
    }
    return smallest > 1e-12 * largest;
  }

  // z1 = G^-1 e_c1 and z2 = G^-1 e_c2 by forward and back substitution with
  // L, the two chains interleaved (each is a sequence of dependent steps).
  void solve_units(int c1, int c2, double* z1, double* z2) const {
    double y1[terms], y2[terms];
    for (int i = 0; i < terms; ++i) {
      double e1 = i == c1 ? 1.0 : 0.0, e2 = i == c2 ? 1.0 : 0.0;
      for (int k = 0; k < i; ++k) {
        e1 -= L_[i][k] * y1[k];
        e2 -= L_[i][k] * y2[k];
      }
      y1[i] = e1 * inverse_pivot_[i];
      y2[i] = e2 * inverse_pivot_[i];
    }
    for (int i = terms - 1; i >= 0; --i) {
      double e1 = y1[i], e2 = y2[i];
      for (int k = i + 1; k < terms; ++k) {
        e1 -= L_[k][i] * z1[k];
        e2 -= L_[k][i] * z2[k];
      }
      z1[i] = e1 * inverse_pivot_[i];
      z2[i] = e2 * inverse_pivot_[i];
    }
  }

  // out = (W P) z, term by term over contiguous columns (vectorises over
  // the samples).
  void combine(const double* z, double* out) const {
    const SampleMatrix WP = weighted_matrix();
    const Eigen::Index n = static_cast<Eigen::Index>(samples_);
    for (Eigen::Index k = 0; k < n; ++k) out[k] = WP(k, 0) * z[0];
    for (int t = 1; t < terms; ++t) {
      const double* column = WP.col(t).data();
      for (Eigen::Index k = 0; k < n; ++k) out[k] += column[k] * z[t];
    }
  }

  SampleMatrix basis_matrix() const {
    return SampleMatrix(workspace_.basis.data(), static_cast<Eigen::Index>(samples_), terms);
  }
  SampleMatrix weighted_matrix() const {
    return SampleMatrix(workspace_.weighted.data(), static_cast<Eigen::Index>(samples_), terms);
  }

  FitWorkspace& workspace_;
  std::size_t samples_ = 0;
  double L_[terms][terms] = {};   // strictly lower part of the Cholesky factor
  double inverse_pivot_[terms] = {}; // 1 / L_jj
};

// Calls f(LocalPolynomialFit<degree, with_constant>(workspace)) for a
// degree known only at run time (1-3), returning what f returns: the
// callers fall back from one degree to the next.
template <bool WithConstant, class F> auto with_polynomial_fit(int degree, FitWorkspace& workspace, F&& f) {
  switch (degree) {
  case 1: return f(LocalPolynomialFit<1, WithConstant>(workspace));
  case 2: return f(LocalPolynomialFit<2, WithConstant>(workspace));
  case 3: return f(LocalPolynomialFit<3, WithConstant>(workspace));
  default: throw std::invalid_argument("polynomial fit: the degree must be 1, 2 or 3");
  }
}

} // namespace sphsw
