// sin and cos of the small angles a step turns through: the drift's arc
// |u| dt / a and the Coriolis half turn -f dt / 2, both a few hundredths of
// a radian at the resolutions run (the time step follows the spacing). By
// their Taylor series, without a branch or a call, so that the loops over
// the particles vectorise; the library's sincos was a tenth of a W6 step
// (perf, docs/measurements/performance.md) at three calls per particle.
//
// For |x| <= small_angle_bound the series through x^13 (sin) and x^14 (cos)
// are exact to round-off: the first omitted terms, x^15 / 15! and
// x^16 / 16!, are below 7e-22 there, far under half an ulp of the results
// (|sin x| >= 0.98 |x| and cos x >= 0.96). Horner's form rounds to within
// 0.6 ulp (tests/solver/test_particle_motion.cpp measures it against long
// double: 0.52 and 0.54 ulp at most). Beyond the bound the callers use std::sin and
// std::cos; which one an angle gets depends on the angle alone, so the
// results do not depend on the rank, the batch or the instruction set.
#pragma once

#include <cmath>

namespace sphsw {

inline constexpr double small_angle_bound = 0.25;

inline bool is_small_angle(double x) { return std::fabs(x) <= small_angle_bound; }

// sin(x) and cos(x) for is_small_angle(x), meaningless beyond it; T is
// double or Lanes (simd_lanes.hpp), the same arithmetic in every lane.
template <class T> [[gnu::always_inline]] inline void small_angle_sine_cosine(T x, T& sine, T& cosine) {
  const T y = x * x;
  sine = x + x * y *
                 (-1.0 / 6 + y * (1.0 / 120 + y * (-1.0 / 5040 + y * (1.0 / 362880 + y * (-1.0 / 39916800 +
                                                                      y * (1.0 / 6227020800.0))))));
  cosine = 1.0 + y * (-1.0 / 2 + y * (1.0 / 24 + y * (-1.0 / 720 + y * (1.0 / 40320 + y * (-1.0 / 3628800 +
                                                                      y * (1.0 / 479001600.0 +
                                                                           y * (-1.0 / 87178291200.0)))))));
}

} // namespace sphsw
