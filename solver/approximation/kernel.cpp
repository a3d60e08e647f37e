#include "solver/approximation/kernel.hpp"

#include <Eigen/Core>
#include <numbers>
#include <vector>

namespace sphsw {

namespace {
// Gauss-Legendre nodes and weights on [-1, 1] by Newton iteration on P_n.
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0.0);
  w.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[i] = z;
    w[i] = 2 / ((1 - z * z) * dp * dp);
  }
}
} // namespace

SphericalKernel::SphericalKernel(KernelShape shape, double support_radius, double sphere_radius)
    : shape_(shape), R_(support_radius), inv_R_(1.0 / support_radius), C_(1.0) {
  if (!(support_radius > 0 && support_radius < std::numbers::pi * sphere_radius))
    throw std::invalid_argument("kernel support must lie in (0, pi a)");
  std::vector<double> x, w;
  gauss_legendre(48, x, w);
  const double smax = support_radius / sphere_radius;
  double integral = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double s = 0.5 * smax * (x[i] + 1.0);
    integral += 0.5 * smax * w[i] * value(sphere_radius * s) * std::sin(s);
  }
  integral *= 2 * std::numbers::pi * sphere_radius * sphere_radius;
  C_ = 1.0 / integral;
}

} // namespace sphsw
