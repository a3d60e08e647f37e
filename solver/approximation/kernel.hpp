// Smoothing kernels of the great-arc distance, normalised on the sphere.
//
// Wendland functions W(q) = C (1 - q)^p P(q), q = r / R in [0, 1], R the
// support radius (twice the smoothing length H). The planar normalisation
// would be off by O((R/a)^2) on the sphere, so C is fixed by
//   2 pi a^2 int_0^{R/a} W(a s) sin(s) ds = 1,
// evaluated by Gauss-Legendre quadrature that is exact to round-off for this
// smooth integrand.
#pragma once

#include "solver/base/names.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace sphsw {

enum class KernelShape { wendland_c2, wendland_c4 };

inline const Names<KernelShape> kernel_shapes{"kernel", {{KernelShape::wendland_c2, "wendland-c2"},
                                                         {KernelShape::wendland_c4, "wendland-c4"}}};

class SphericalKernel {
public:
  SphericalKernel(KernelShape shape, double support_radius, double sphere_radius);

  double support() const { return R_; }
  KernelShape shape() const { return shape_; }
  double normalisation() const { return C_; }

  // W(r) for r >= 0; zero beyond the support.
  double value(double r) const {
    const double q = r * inv_R_;
    if (q >= 1.0) return 0.0;
    const double s = 1.0 - q, s2 = s * s, s4 = s2 * s2;
    if (shape_ == KernelShape::wendland_c2) return C_ * s4 * (1.0 + 4.0 * q);
    return C_ * s4 * s2 * (1.0 + q * (6.0 + q * (35.0 / 3.0)));
  }

  // dW/dr (<= 0).
  double derivative(double r) const {
    const double q = r * inv_R_;
    if (q >= 1.0) return 0.0;
    const double s = 1.0 - q, s3 = s * s * s;
    if (shape_ == KernelShape::wendland_c2) return C_ * inv_R_ * (-20.0 * q * s3);
    // d/dq (1-q)^6 (1 + 6q + 35/3 q^2) = -(56/3) q (1 + 5q) (1-q)^5
    return C_ * inv_R_ * (-56.0 / 3.0 * q * (1.0 + 5.0 * q) * s3 * s * s);
  }

  // Both at once, for the pair loops.
  void value_and_derivative(double r, double& w, double& dw) const {
    w = value(r);
    dw = derivative(r);
  }

  // W for n distances at once: the values of values_and_derivatives(), to
  // the bit, without the derivatives.
  void values(const double* r, double* w, std::size_t n) const {
    if (shape_ == KernelShape::wendland_c2) {
      for (std::size_t k = 0; k < n; ++k) {
        const double q = std::min(r[k] * inv_R_, 1.0);
        const double s = 1.0 - q, s2 = s * s, s4 = s2 * s2;
        w[k] = C_ * s4 * (1.0 + 4.0 * q);
      }
    } else {
      for (std::size_t k = 0; k < n; ++k) {
        const double q = std::min(r[k] * inv_R_, 1.0);
        const double s = 1.0 - q, s2 = s * s, s4 = s2 * s2;
        w[k] = C_ * s4 * s2 * (1.0 + q * (6.0 + q * (35.0 / 3.0)));
      }
    }
  }

  // Both for n distances at once, without branches so that the loop
  // vectorises: q is clamped to 1, where the Wendland factor (1 - q)^4
  // makes both exactly zero, the values of value() and derivative() there.
  void values_and_derivatives(const double* r, double* w, double* dw, std::size_t n) const {
    if (shape_ == KernelShape::wendland_c2) {
      for (std::size_t k = 0; k < n; ++k) {
        const double q = std::min(r[k] * inv_R_, 1.0);
        const double s = 1.0 - q, s2 = s * s, s3 = s2 * s, s4 = s2 * s2;
        w[k] = C_ * s4 * (1.0 + 4.0 * q);
        dw[k] = C_ * inv_R_ * (-20.0 * q * s3);
      }
    } else {
      for (std::size_t k = 0; k < n; ++k) {
        const double q = std::min(r[k] * inv_R_, 1.0);
        const double s = 1.0 - q, s2 = s * s, s3 = s2 * s, s4 = s2 * s2;
        w[k] = C_ * s4 * s2 * (1.0 + q * (6.0 + q * (35.0 / 3.0)));
        dw[k] = C_ * inv_R_ * (-56.0 / 3.0 * q * (1.0 + 5.0 * q) * s3 * s * s);
      }
    }
  }

private:
  KernelShape shape_;
  double R_, inv_R_, C_;
};

} // namespace sphsw
