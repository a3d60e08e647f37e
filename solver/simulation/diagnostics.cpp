#include "solver/simulation/diagnostics.hpp"

#include "solver/parallel/reproducible_sum.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sphsw {

DiagnosticRecord measure_invariants(const Particles& p, const std::vector<double>& zeta,
                                    const std::vector<double>& hs, const std::vector<double>& f,
                                    double gravity, MPI_Comm comm) {
  DiagnosticRecord d;
  double bounds[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  enum { mass, energy, enstrophy, lx, ly, lz, quantities };
  std::vector<std::vector<double>> terms(quantities, std::vector<double>(p.owned));
  for (std::size_t i = 0; i < p.owned; ++i) {
    const Vec3 X = p.position(i), U = p.velocity(i);
    const double m = p.m[i], h = p.h[i];
    const double bottom = hs.empty() ? 0.0 : hs[i];
    terms[mass][i] = m;
    terms[energy][i] = m * (0.5 * U.squaredNorm() + gravity * (0.5 * h + bottom));
    const double q = zeta[i] + f[i];
    // A particle without mass (a tracer particle with h = 0 in an
    // advection-only run) holds no fluid and contributes nothing.
    terms[enstrophy][i] = m != 0.0 ? m * q * q / (2 * h * h) : 0.0;
    const Vec3 L = m * X.cross(U);
    terms[lx][i] = L.x();
    terms[ly][i] = L.y();
    terms[lz][i] = L.z();
    bounds[0] = std::min(bounds[0], h);
    bounds[1] = std::min(bounds[1], -h);
  }
  const std::vector<double> sums = reproducible_sums(terms, comm);
  MPI_Allreduce(MPI_IN_PLACE, bounds, 2, MPI_DOUBLE, MPI_MIN, comm); // min and max: exact in any order
  d.mass = sums[mass];
  d.energy = sums[energy];
  d.enstrophy = sums[enstrophy];
  d.angular_momentum = Vec3(sums[lx], sums[ly], sums[lz]);
  d.h_min = bounds[0];
  d.h_max = -bounds[1];
  return d;
}

void measure_disorder(DiagnosticRecord& d, const std::vector<double>& deviation, const std::vector<double>& moment,
                      const std::vector<double>& nearest, std::size_t global_particles, double mean_spacing,
                      MPI_Comm comm) {
  std::vector<std::vector<double>> squares(2, std::vector<double>(deviation.size()));
  double extremes[3] = {0, 0, std::numeric_limits<double>::infinity()}; // max, max, -min
  for (std::size_t i = 0; i < deviation.size(); ++i) {
    squares[0][i] = deviation[i] * deviation[i];
    squares[1][i] = moment[i] * moment[i];
    extremes[0] = std::max(extremes[0], std::abs(deviation[i]));
    extremes[1] = std::max(extremes[1], moment[i]);
    extremes[2] = std::min(extremes[2], nearest[i]);
  }
  const std::vector<double> sums = reproducible_sums(squares, comm);
  double maxima[2] = {extremes[0], extremes[1]};
  MPI_Allreduce(MPI_IN_PLACE, maxima, 2, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(MPI_IN_PLACE, &extremes[2], 1, MPI_DOUBLE, MPI_MIN, comm);
  const double n = static_cast<double>(global_particles);
  d.has_disorder = true;
  d.kernel_sum_rms = std::sqrt(sums[0] / n);
  d.first_moment_rms = std::sqrt(sums[1] / n);
  d.kernel_sum_max = maxima[0];
  d.first_moment_max = maxima[1];
  d.spacing_min_over_mean = extremes[2] / mean_spacing;
}

} // namespace sphsw
