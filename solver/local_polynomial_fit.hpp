// Weighted least-squares fit of a polynomial in the tangent-plane
// coordinates of a point of the sphere: the building block of the
// least-squares gradient (pair_interactions.cpp) and of the moving-least-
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

#include <cmath>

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

class LocalPolynomialFit {
public:
  static constexpr int max_terms = 10; // degree 3 with the constant
  // Sized at compile time so that a fit per particle allocates nothing.
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_terms, max_terms>;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, max_terms, 1>;

  LocalPolynomialFit(int degree, bool with_constant) : degree_(degree), first_(with_constant ? 0 : 1) {
    terms_ = (degree + 1) * (degree + 2) / 2 - first_;
    G_.setZero(terms_, terms_);
  }

  int terms() const { return terms_; }
  int degree() const { return degree_; }

  // The basis at (xi, eta), terms() values.
  void basis(double xi, double eta, double* phi) const {
    double all[max_terms];
    int k = 0;
    all[k++] = 1.0;
    for (int d = 1; d <= degree_; ++d) {
      // Degree d from degree d - 1: xi times each, then eta times the last.
      const int previous = k - d;
      for (int b = 0; b < d; ++b) all[k++] = xi * all[previous + b];
      all[k++] = eta * all[previous + d - 1];
    }
    for (int t = 0; t < terms_; ++t) phi[t] = all[t + first_];
  }

  void add(double xi, double eta, double weight) {
    double phi[max_terms];
    basis(xi, eta, phi);
    for (int a = 0; a < terms_; ++a)
      for (int b = a; b < terms_; ++b) G_(a, b) += weight * phi[a] * phi[b];
    ++samples_;
  }

  // Factorises the normal matrix; false if it is singular or too badly
  // conditioned for the coefficients to mean anything (fewer samples than
  // terms, or samples on a curve of the degree's polynomials).
  bool solve() {
    if (samples_ < terms_) return false;
    G_ = G_.selfadjointView<Eigen::Upper>();
    ldlt_.compute(G_);
    if (ldlt_.info() != Eigen::Success || !ldlt_.isPositive()) return false;
    const auto d = ldlt_.vectorD();
    // Reciprocal condition estimate of the scaled matrix.
    return d.minCoeff() > 1e-12 * d.maxCoeff();
  }

  // z = G^-1 e_c: the weight of sample j in the coefficient of basis term c
  // is weight_j * phi_j . z.
  Vector dual(int c) const {
    Vector e = Vector::Zero(terms_);
    e(c) = 1.0;
    return ldlt_.solve(e);
  }

  // Index of the constant, d/dxi and d/deta terms in this basis.
  int constant_term() const { return 0 - first_; }
  int xi_term() const { return 1 - first_; }
  int eta_term() const { return 2 - first_; }

private:
  int degree_, first_, terms_ = 0, samples_ = 0;
  Matrix G_;
  Eigen::LDLT<Matrix> ldlt_;
};

} // namespace sphsw
