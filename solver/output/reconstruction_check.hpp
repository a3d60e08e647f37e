// The output's own check: the depth reconstructed on the grid must stay
// within a margin of the particles' depths. Quadratic MLS (and its
// twicing) is exact for quadratics but not bounded: with too few
// neighbours in the kernel's support (a small --eta) its fits are nearly
// singular and the grid depth swings far outside anything the particles
// hold (W2, N = 642, --eta 0.8: grid h from -2169 to 5390 m, particles
// 1099 to 3140 m), which no score of the file would catch as the solver's
// fault. Such fields are refused (RunUnreconstructable) instead of written.
#pragma once

#include "solver/particles/particle_snapshot.hpp"

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphsw {

// How far beyond the particles' range [min, max] the grid depth may go, as
// a fraction of max - min. Measured worst over- or undershoot of the
// default twicing at N = 642 (the coarsest run; it shrinks with N), every
// output of each case's default run: W5 0.098 (the depth over the
// mountain), W1 0.043 (the cosine bell's edge, eta 1.0), GAL 0.021, W6
// 0.015, W4 0.012, LSB 0.005, W2 0.003, W3 0.0002; W1 with --jitter 0.4
// 0.123, W5 with the C4 kernel 0.098, with plain MLS 0.047, GAL perturbed
// 0.033. 0.25 is twice the worst of these, and the failing runs are far
// beyond it (W2 --eta 0.8: 0.037 at day 0.5, 1.6 at day 1, 20 at day
// 1.06; W1 --eta 0.8: 6.2).
inline constexpr double reconstruction_margin = 0.25;

// Thrown when an output's grid depth is beyond the margin: no file is written.
struct RunUnreconstructable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Empty when the grid depth 'grid_h' (NaN cells, holes of the particle set,
// are left to the validation) is within the margin of the particle depths
// 'particle_h'; else one line: the day, the two ranges and the margin.
std::optional<std::string> depth_reconstruction_problem(const std::vector<double>& grid_h,
                                                        const std::vector<double>& particle_h, double time);

} // namespace sphsw
