#include "solver/mass_fit.hpp"

#include "solver/pair_interactions.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sphsw {

MassFitReport fit_masses(Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                         double radius, const std::vector<double>& target) {
  const Eigen::SparseMatrix<double> A = kernel_matrix(p, list, kernel, radius);
  const Eigen::Map<const Eigen::VectorXd> h(target.data(), static_cast<Eigen::Index>(p.owned));
  // A is symmetric and, for Wendland kernels of these supports, positive
  // definite in practice; conjugate gradients with a Jacobi preconditioner
  // converge in a few tens of iterations. The initial guess is the naive
  // mass h / (sum_j W_ij).
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
  cg.setTolerance(1e-14);
  cg.setMaxIterations(2000);
  cg.compute(A);
  const Eigen::VectorXd row_sum = A * Eigen::VectorXd::Ones(A.rows());
  const Eigen::VectorXd guess = h.cwiseQuotient(row_sum);
  Eigen::VectorXd m = cg.solveWithGuess(h, guess);
  MassFitReport r;
  r.iterations = static_cast<int>(cg.iterations());
  if (cg.info() != Eigen::Success) {
    // CG may stall if A is not positive definite; BiCGSTAB does not need it.
    Eigen::BiCGSTAB<Eigen::SparseMatrix<double>> bicg;
    bicg.setTolerance(1e-14);
    bicg.compute(A);
    m = bicg.solveWithGuess(h, guess);
    r.iterations += static_cast<int>(bicg.iterations());
    if (bicg.info() != Eigen::Success && (A * m - h).norm() > 1e-10 * h.norm())
      throw std::runtime_error("mass fit did not converge");
  }
  r.solver_residual = (A * m - h).norm() / h.norm();
  const Eigen::VectorXd sum = A * m;
  r.max_relative_error = (sum - h).cwiseAbs().maxCoeff() / h.cwiseAbs().maxCoeff();
  r.min_mass = m.minCoeff();
  r.max_mass = m.maxCoeff();
  for (std::size_t i = 0; i < p.owned; ++i) p.m[i] = m[static_cast<Eigen::Index>(i)];
  return r;
}

} // namespace sphsw
