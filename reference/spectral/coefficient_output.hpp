// The spectral coefficients of a run's output states, stored beside its
// 1-degree fields (sphsw-spectral run --coefficients; group `coefficients`
// of docs/user/file_contract.md) so that a scorer can synthesise the
// reference exactly at any model's points (validate/sphsw_validate/files/spectral.py).
//
// Fields, in libsharp's orthonormal convention (harmonic_transform.hpp):
//   surface_height  the free surface (Phi + Phi_s) / g [m], at T;
//   vorticity       zeta [1/s], at T;
//   wind_x, _y, _z  the Cartesian components of the wind [m/s] (x towards
//                   lat 0 lon 0, z towards the north pole), at T + 1: the
//                   components of a tangent field grad chi + k x grad psi
//                   with chi, psi of degree <= T are of degree <= T + 1, so
//                   three scalar syntheses give the wind at any point, with
//                   no spin-weighted functions and no pole singularity.
// The Cartesian wind is analysed on a Gaussian grid of T + 2 rings and
// 2T + 4 longitudes, on which the analysis of a degree-(T + 1) field is
// exact (Gauss quadrature of degree 2T + 3 in sin(lat), 2T + 4 > 2(T + 1)
// longitudes).
#pragma once

#include "reference/spectral/harmonic_transform.hpp"
#include "reference/spectral/model_state.hpp"

#include <memory>
#include <vector>

namespace sphsw::spectral {

class CoefficientRecorder {
public:
  CoefficientRecorder(int truncation, double radius, double gravity);

  // Records the state at time t [s]: surface_geopotential is Phi_s at T.
  void record(double t, const ModelState& state, const Coefficients& surface_geopotential);

  // Writes the group `coefficients` into the open netCDF file ncid.
  void add_group(int ncid) const;

private:
  Truncation truncation_, wind_truncation_;
  double radius_, gravity_;
  std::unique_ptr<HarmonicTransform> synthesis_, analysis_; // at T and T + 1, on one Gaussian grid
  std::vector<double> times_;
  std::vector<Coefficients> surface_, vorticity_, wind_x_, wind_y_, wind_z_;
};

} // namespace sphsw::spectral
