// The depth pass's building blocks, shared by the passes that make the pair
// geometry (pair_geometry.cpp) and the sweep that fits the gradient weights
// chunk by chunk while its pairs are in cache (gradient_weights.cpp).
// Templates in a header so that each caller's with_instruction_set()
// variant inlines them (instruction_set.hpp: gnu::flatten sees only what it
// can inline).
#pragma once

#include "solver/base/geometry.hpp"
#include "solver/sph/pair_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace sphsw::pair_pass_parts {

// The kernel terms of one particle's compacted pairs from their squared
// chords d2 (unit sphere): W_ij, and with 'Full' c_ij and q_ij = W'/s_ij.
// The one place they are computed, so that pair_geometry() and
// complete_pair_geometry() give the same bits.
template <bool Full> struct PairTerms {
  std::vector<double> arc, sine, dw;
  void compute(const double* d2, std::size_t n, double farthest2, double radius, const SphericalKernel& kernel,
               double* w, double* cosine, double* dw_over_sin) {
    arc.resize(n);
    if (Full) {
      sine.resize(n);
      dw.resize(n);
    }
    for (std::size_t k = 0; k < n; ++k) {
      // cos(theta) = 1 - d^2/2 and sin(theta) = d sqrt(1 - d^2/4) for the
      // chord d: exact identities, accurate for close pairs.
      const double d = std::sqrt(d2[k]);
      if (Full) {
        sine[k] = d * std::sqrt(1.0 - 0.25 * d2[k]);
        cosine[k] = 1.0 - 0.5 * d2[k];
      }
      arc[k] = radius * central_angle_from_chord_series(d);
    }
    // Pairs beyond the chord series' range (coarse sets, N below about
    // 3000): all of the particle's redone with asin.
    if (!chord_in_series_range(std::sqrt(farthest2)))
      for (std::size_t k = 0; k < n; ++k) arc[k] = radius * central_angle_from_chord(std::sqrt(d2[k]));
    if (!Full) {
      kernel.values(arc.data(), w, n);
      return;
    }
    kernel.values_and_derivatives(arc.data(), w, dw.data(), n);
    // s > 0 for distinct points; dw -> 0 linearly as r -> 0, so q stays
    // finite (and zero for coincident points, whose s is replaced by 1).
    for (std::size_t k = 0; k < n; ++k) dw_over_sin[k] = dw[k] / (sine[k] > 0 ? sine[k] : 1.0);
  }
};

// Empties g for a pass over the owned particles.
template <bool Full>
void start_pair_pass(const Particles& p, const NeighbourList& list, PairGeometry& g, std::vector<double>* depth) {
  g.start.assign(p.owned + 1, 0);
  for (auto* a : {&g.cos_angle, &g.w, &g.dw_over_sin}) a->clear();
  g.index.clear();
  const std::size_t reserve = list.pairs();
  g.index.reserve(reserve);
  g.w.reserve(reserve);
  if (Full) {
    g.cos_angle.reserve(reserve);
    g.dw_over_sin.reserve(reserve);
    depth->resize(p.size());
  }
}

// The depth pass over owned particles begin .. end - 1, appended to g
// (after start_pair_pass() and the particles before begin). Per particle,
// in three loops: the listed pairs are tested and the pairs inside the
// support compacted (a branch per pair), then the geometry and the kernel
// of the compacted pairs are computed without branches, so that they
// vectorise. With 'Full' the pair geometry's c_ij and q_ij and the
// summation depth too, else W_ij alone. Every loop is element by element
// or a sum in pair order, so the results are the same on each instruction
// set.
template <bool Full>
void pair_pass_over(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius,
                    PairGeometry& g, std::vector<double>* depth, std::size_t begin, std::size_t end) {
  const double inv_a = 1.0 / radius, w0 = kernel.value(0.0);
  // Chord of the support: pairs in the Verlet skin beyond it are skipped on
  // the squared chord, before any transcendental function.
  const double chord_max = 2.0 * std::sin(0.5 * kernel.support() / radius);
  const double chord2_max = chord_max * chord_max;
  std::vector<std::uint32_t> inside;
  std::vector<double> chord2, w, cosine, dw_over_sin;
  PairTerms<Full> terms;
  for (std::size_t i = begin; i < end; ++i) {
    const double xi = p.x[i] * inv_a, yi = p.y[i] * inv_a, zi = p.z[i] * inv_a;
    const std::size_t listed = list.start[i + 1] - list.start[i];
    inside.resize(listed);
    chord2.resize(listed);
    std::size_t n = 0;
    double farthest2 = 0;
    for (std::size_t k = list.start[i]; k < list.start[i + 1]; ++k) {
      const std::uint32_t j = list.index[k];
      const double dx = xi - p.x[j] * inv_a, dy = yi - p.y[j] * inv_a, dz = zi - p.z[j] * inv_a;
      const double d2 = dx * dx + dy * dy + dz * dz;
      inside[n] = j;
      chord2[n] = d2;
      const bool in_support = d2 < chord2_max;
      farthest2 = in_support ? std::max(farthest2, d2) : farthest2;
      n += in_support;
    }
    w.resize(n);
    if (Full) {
      cosine.resize(n);
      dw_over_sin.resize(n);
    }
    terms.compute(chord2.data(), n, farthest2, radius, kernel, w.data(), cosine.data(), dw_over_sin.data());
    if (Full) {
      double sum = p.m[i] * w0;
      for (std::size_t k = 0; k < n; ++k) sum += p.m[inside[k]] * w[k];
      (*depth)[i] = sum;
      g.cos_angle.insert(g.cos_angle.end(), cosine.begin(), cosine.end());
      g.dw_over_sin.insert(g.dw_over_sin.end(), dw_over_sin.begin(), dw_over_sin.end());
    }
    g.index.insert(g.index.end(), inside.begin(), inside.begin() + static_cast<std::ptrdiff_t>(n));
    g.w.insert(g.w.end(), w.begin(), w.end());
    g.start[i + 1] = g.index.size();
  }
}

} // namespace sphsw::pair_pass_parts
