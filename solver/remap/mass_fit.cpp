#include "solver/remap/mass_fit.hpp"

#include "solver/base/geometry.hpp"
#include "solver/parallel/reproducible_sum.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sphsw {

namespace {

// The rows of A for the owned particles, A_ij = W(r_ij) with the diagonal
// W(0) first and then the neighbours in the list's order (global id): each
// row's sum is then taken in the same order whatever the decomposition.
struct KernelRows {
  std::vector<std::size_t> start;
  std::vector<std::uint32_t> column; // particle index: owned or ghost
  std::vector<double> value;
  double diagonal = 0;

  void multiply(const std::vector<double>& x, std::vector<double>& y) const {
    const std::size_t n = start.size() - 1;
    for (std::size_t i = 0; i < n; ++i) {
      double s = diagonal * x[i];
      for (std::size_t k = start[i]; k < start[i + 1]; ++k) s += value[k] * x[column[k]];
      y[i] = s;
    }
  }
};

KernelRows kernel_rows(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius) {
  KernelRows A;
  A.diagonal = kernel.value(0.0);
  A.start.assign(p.owned + 1, 0);
  A.column.reserve(list.pairs());
  A.value.reserve(list.pairs());
  const double chord_limit = kernel.support() / radius; // the chord is shorter than the arc
  for (std::size_t i = 0; i < p.owned; ++i) {
    const Vec3 ni = p.position(i) / radius;
    for (std::size_t k = list.start[i]; k < list.start[i + 1]; ++k) {
      const std::size_t j = list.index[k];
      const Vec3 nj = p.position(j) / radius;
      if ((ni - nj).squaredNorm() >= chord_limit * chord_limit) continue;
      const double w = kernel.value(radius * central_angle(ni, nj));
      if (w > 0) {
        A.column.push_back(static_cast<std::uint32_t>(j));
        A.value.push_back(w);
      }
    }
    A.start[i + 1] = A.column.size();
  }
  return A;
}

// Global dot products of owned entries, as reproducible sums: the same bits
// at any rank count, so every rank takes the same CG path.
class Dots {
public:
  Dots(std::size_t owned, MPI_Comm comm) : owned_(owned), comm_(comm) {}
  std::vector<double> operator()(const std::vector<std::pair<const std::vector<double>*, const std::vector<double>*>>& pairs) {
    terms_.resize(pairs.size());
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      terms_[q].resize(owned_);
      const auto& a = *pairs[q].first;
      const auto& b = *pairs[q].second;
      for (std::size_t i = 0; i < owned_; ++i) terms_[q][i] = a[i] * b[i];
    }
    return reproducible_sums(terms_, comm_);
  }

private:
  std::size_t owned_;
  MPI_Comm comm_;
  std::vector<std::vector<double>> terms_;
};

} // namespace

MassFitReport fit_masses(Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius,
                         const std::vector<double>& target, MPI_Comm comm, const GhostRefresh& refresh_ghosts) {
  const std::size_t owned = p.owned, all = p.size();
  const KernelRows A = kernel_rows(p, list, kernel, radius);
  auto refresh = [&](std::vector<double>& x) {
    if (refresh_ghosts) refresh_ghosts(x);
  };
  std::vector<double> h(target.begin(), target.begin() + static_cast<std::ptrdiff_t>(owned));
  // Conjugate gradients with a Jacobi preconditioner (A is symmetric and,
  // for Wendland kernels of these supports, positive definite in practice:
  // a few tens of iterations). Written out rather than Eigen's solver so that
  // the matrix is distributed (each rank its rows, the ghosts' entries of the
  // search direction refreshed from their owners) and every dot product is a
  // reproducible sum: the masses are bitwise the same at any rank count. The
  // initial guess is the naive mass h / (sum_j W_ij).
  std::vector<double> ones(all, 1.0), row_sum(owned);
  A.multiply(ones, row_sum);
  std::vector<double> m(all, 0.0), r(owned), z(owned), d(all, 0.0), q(owned);
  for (std::size_t i = 0; i < owned; ++i) m[i] = h[i] / row_sum[i];
  refresh(m);
  A.multiply(m, q);
  for (std::size_t i = 0; i < owned; ++i) {
    r[i] = h[i] - q[i];
    z[i] = r[i] / A.diagonal;
    d[i] = z[i];
  }
  refresh(d);
  Dots dot(owned, comm);
  auto start = dot({{&h, &h}, {&r, &z}, {&r, &r}});
  const double h_norm2 = start[0];
  double rz = start[1], rr = start[2];
  // Eigen's criterion, kept: |r| <= 1e-14 |h|.
  const double threshold = std::max(1e-28 * h_norm2, std::numeric_limits<double>::min());
  MassFitReport report;
  int it = 0;
  const int max_iterations = 2000;
  while (rr > threshold && it < max_iterations) {
    A.multiply(d, q);
    const double dq = dot({{&d, &q}})[0];
    const double alpha = rz / dq;
    for (std::size_t i = 0; i < owned; ++i) {
      m[i] += alpha * d[i];
      r[i] -= alpha * q[i];
      z[i] = r[i] / A.diagonal;
    }
    const auto next = dot({{&r, &z}, {&r, &r}});
    const double beta = next[0] / rz;
    rz = next[0];
    rr = next[1];
    for (std::size_t i = 0; i < owned; ++i) d[i] = z[i] + beta * d[i];
    refresh(d);
    ++it;
  }
  refresh(m);
  report.iterations = it;
  A.multiply(m, q); // the summation depth of the fitted masses
  for (std::size_t i = 0; i < owned; ++i) r[i] = q[i] - h[i];
  const double residual2 = dot({{&r, &r}})[0];
  report.solver_residual = std::sqrt(residual2 / h_norm2);
  if (!(report.solver_residual <= 1e-10))
    throw std::runtime_error("mass fit did not converge: relative residual " +
                             std::to_string(report.solver_residual) + " after " + std::to_string(it) +
                             " conjugate-gradient iterations");
  // Maxima and minima are exact in any order.
  double extremes[4] = {0, 0, std::numeric_limits<double>::infinity(), 0}; // max|err|, max|h|, min m, max m
  double& max_error = extremes[0];
  double& max_depth = extremes[1];
  for (std::size_t i = 0; i < owned; ++i) {
    max_error = std::max(max_error, std::abs(r[i]));
    max_depth = std::max(max_depth, std::abs(h[i]));
    extremes[2] = std::min(extremes[2], m[i]);
    extremes[3] = std::max(extremes[3], m[i]);
  }
  extremes[2] = -extremes[2];
  MPI_Allreduce(MPI_IN_PLACE, extremes, 4, MPI_DOUBLE, MPI_MAX, comm);
  report.max_relative_error = max_error / max_depth;
  report.min_mass = -extremes[2];
  report.max_mass = extremes[3];
  for (std::size_t i = 0; i < all; ++i) p.m[i] = m[i];
  return report;
}

} // namespace sphsw
