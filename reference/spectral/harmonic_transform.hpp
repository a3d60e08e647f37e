// Spherical harmonic transforms between a triangular truncation and a ring
// grid, done by libsharp (Reinecke & Seljebotn 2013): its Legendre
// recursions are stable to degrees far beyond T213, it vectorises, and it
// does the longitude FFTs itself. Coefficients are those of libsharp's
// orthonormal harmonics (integral of |Y_lm|^2 over the unit sphere = 1).
//
// Winds are transformed as spin-1 fields, which is what a tangent vector
// field is: no 1/cos(lat) factors, no pole problem. On the unit sphere, with
// Q the colatitude (southward) and U the eastward component, libsharp's
// spin-1 synthesis of (E, B) = sqrt(l (l+1)) (chi, psi) gives
//   (Q, U) = grad chi + k x grad psi
// (checked against libsharp's first-derivative synthesis, and in
// tests/spectral against analytic solid-body rotations). So on
// the sphere of radius a, with zeta = lap psi and delta = lap chi,
//   E = -a delta / sqrt(l (l+1)),   B = -a zeta / sqrt(l (l+1)),
// and the analysis of any tangent field F gives its divergence and curl
//   div F = -sqrt(l (l+1)) E / a,  k . curl F = -sqrt(l (l+1)) B / a.
#pragma once

#include "reference/spectral/ring_grid.hpp"
#include "reference/spectral/spectral_truncation.hpp"

#include <memory>
#include <vector>

namespace sphsw::spectral {

using GridValues = std::vector<double>;

class HarmonicTransform {
public:
  // 'grid' must carry quadrature weights (a Gaussian grid) for analysis.
  HarmonicTransform(const Truncation& truncation, RingGrid grid, double radius);
  ~HarmonicTransform();
  HarmonicTransform(const HarmonicTransform&) = delete;
  HarmonicTransform& operator=(const HarmonicTransform&) = delete;

  const Truncation& truncation() const { return truncation_; }
  const RingGrid& grid() const { return grid_; }
  double radius() const { return radius_; }

  void synthesise(const Coefficients& scalar, GridValues& values) const;
  void analyse(const GridValues& values, Coefficients& scalar) const;

  // Zonal (east) and meridional (north) wind from vorticity and divergence.
  void synthesise_wind(const Coefficients& vorticity, const Coefficients& divergence, GridValues& east,
                       GridValues& north) const;
  // Divergence and curl k . (grad x F) of a tangent field F = (east, north).
  void analyse_divergence_curl(const GridValues& east, const GridValues& north, Coefficients& divergence,
                               Coefficients& curl) const;

private:
  Truncation truncation_;
  RingGrid grid_;
  double radius_;
  struct LibsharpPlan; // libsharp's geometry and coefficient layout (its types are anonymous structs)
  std::unique_ptr<LibsharpPlan> plan_;
  mutable GridValues colatitude_component_, east_component_; // spin-1 work maps
  mutable Coefficients gradient_part_, curl_part_;            // E and B
};

} // namespace sphsw::spectral
