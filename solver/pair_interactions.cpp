#include "solver/pair_interactions.hpp"

#include "solver/geometry.hpp"
#include "solver/polynomial_fit_batch.hpp"
#include "solver/local_polynomial_fit.hpp"
#include "solver/mls_constant_weights.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace sphsw {

namespace {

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

// div_s u_i = sum_j g_ij . (u_j - u_i) for owned i = begin .. end - 1.
void divergence_over(const Particles& p, const PairGeometry& g, std::size_t begin, std::size_t end,
                     double* divergence) {
  for (std::size_t i = begin; i < end; ++i) {
    double sum = 0;
    for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) {
      const std::size_t j = g.index[k];
      sum += g.gx[k] * (p.u[j] - p.u[i]) + g.gy[k] * (p.v[j] - p.v[i]) + g.gz[k] * (p.w[j] - p.w[i]);
    }
    divergence[i] = sum;
  }
}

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

template <bool Full>
void pair_pass(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius,
               PairGeometry& g, std::vector<double>* depth, InstructionSet set) {
  start_pair_pass<Full>(p, list, g, depth);
  with_instruction_set(set, [&] { pair_pass_over<Full>(p, list, kernel, radius, g, depth, 0, p.owned); });
}

} // namespace

void summation_depth(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                     double radius, PairGeometry& g, std::vector<double>& depth) {
  summation_depth(p, list, kernel, radius, g, depth, instruction_set_in_use());
}

void summation_depth(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                     double radius, PairGeometry& g, std::vector<double>& depth, InstructionSet set) {
  pair_pass<true>(p, list, kernel, radius, g, &depth, set);
}

void pair_weights(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius,
                  PairGeometry& g, InstructionSet set) {
  pair_pass<false>(p, list, kernel, radius, g, nullptr, set);
}

void pair_weights(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius,
                  PairGeometry& g) {
  pair_weights(p, list, kernel, radius, g, instruction_set_in_use());
}

void complete_pair_geometry(const Particles& p, const SphericalKernel& kernel, double radius, PairGeometry& g) {
  if (g.complete()) return;
  g.cos_angle.resize(g.pairs());
  g.dw_over_sin.resize(g.pairs());
  const double inv_a = 1.0 / radius;
  std::vector<double> chord2, w;
  PairTerms<true> terms;
  // On the instruction set in use, as the depth pass (its loops are element
  // by element: the same bits): a diagnostic step completes every pair.
  with_instruction_set(instruction_set_in_use(), [&] {
    for (std::size_t i = 0; i < p.owned; ++i) {
      const double xi = p.x[i] * inv_a, yi = p.y[i] * inv_a, zi = p.z[i] * inv_a;
      const std::size_t begin = g.start[i], n = g.start[i + 1] - begin;
      chord2.resize(n);
      w.resize(n);
      double farthest2 = 0;
      for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t j = g.index[begin + k];
        const double dx = xi - p.x[j] * inv_a, dy = yi - p.y[j] * inv_a, dz = zi - p.z[j] * inv_a;
        chord2[k] = dx * dx + dy * dy + dz * dz;
        farthest2 = std::max(farthest2, chord2[k]);
      }
      terms.compute(chord2.data(), n, farthest2, radius, kernel, w.data(), &g.cos_angle[begin], &g.dw_over_sin[begin]);
    }
  });
}

namespace {

// One particle's fit by LocalPolynomialFit, from degree 'degree' down until
// one is determined (zero weights if none is): the particles whose batched
// fit failed.
void fit_one_particle(const Particles& p, std::size_t i, double radius, double smoothing_length, int degree,
                      PairGeometry& g, FitWorkspace& workspace) {
  const double inv_a = 1.0 / radius, inv_s = radius / smoothing_length, inv_H = 1.0 / smoothing_length;
  const TangentFrame frame(Eigen::Vector3d(p.x[i], p.y[i], p.z[i]) * inv_a);
  const std::size_t begin = g.start[i], end = g.start[i + 1];
  std::vector<double> xi(end - begin), eta(end - begin), along_e1(end - begin), along_e2(end - begin);
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t j = g.index[k];
    const Eigen::Vector3d d = Eigen::Vector3d(p.x[j], p.y[j], p.z[j]) * inv_a - frame.n;
    xi[k - begin] = d.dot(frame.e1) * inv_s;
    eta[k - begin] = d.dot(frame.e2) * inv_s;
  }
  for (int order = degree; order >= 1; --order) {
    const bool solved = with_polynomial_fit<false>(order, workspace, [&](auto fit) {
      if (!fit.fit(end - begin, xi.data(), eta.data(), &g.w[begin])) return false;
      fit.sample_weights(fit.xi_term(), along_e1.data(), fit.eta_term(), along_e2.data());
      return true;
    });
    if (!solved) {
      ++g.fit_fallbacks;
      continue;
    }
    for (std::size_t k = begin; k < end; ++k) {
      const double c1 = along_e1[k - begin] * inv_H, c2 = along_e2[k - begin] * inv_H;
      g.gx[k] = c1 * frame.e1.x() + c2 * frame.e2.x();
      g.gy[k] = c1 * frame.e1.y() + c2 * frame.e2.y();
      g.gz[k] = c1 * frame.e1.z() + c2 * frame.e2.z();
    }
    return;
  }
  for (auto* weights : {&g.gx, &g.gy, &g.gz})
    std::fill(weights->begin() + static_cast<std::ptrdiff_t>(begin),
              weights->begin() + static_cast<std::ptrdiff_t>(end), 0.0);
}

// The fits of 'Degree' for owned particles begin .. end - 1, eight at a
// time (polynomial_fit_batch.hpp); the particles whose fit is not
// determined are added to 'undetermined' for fall_back().
template <int Degree>
void batched_gradient_weights(const Particles& p, double radius, double smoothing_length, PairGeometry& g,
                              std::vector<std::size_t>& undetermined, std::size_t begin, std::size_t end) {
  const double inv_a = 1.0 / radius, inv_s = radius / smoothing_length, inv_H = 1.0 / smoothing_length;
  // Per batch: the neighbours' positions and weights gathered lane by lane
  // into memory (a lane's pairs are contiguous), then everything else on
  // whole Lanes, then the weights scattered back lane by lane. Filling a
  // vector one lane at a time in registers stalls on every lane (narrow
  // stores forwarded to a wide load); in memory the loads come later.
  LaneArray xj, yj, zj, xi, eta, w, gx, gy, gz;
  for (std::size_t first = begin; first < end; first += lane_count) {
    // Lane l is particle first + l; lanes past the last particle have no
    // samples (their fit fails and is ignored).
    std::size_t start[lane_count], count[lane_count];
    alignas(64) double frame[9][lane_count] = {};
    std::size_t samples = 0;
    for (int l = 0; l < lane_count; ++l) {
      const std::size_t i = first + static_cast<std::size_t>(l);
      start[l] = i < end ? g.start[i] : 0;
      count[l] = i < end ? g.start[i + 1] - g.start[i] : 0;
      samples = std::max(samples, count[l]);
      if (i >= end) continue;
      const TangentFrame f(Eigen::Vector3d(p.x[i], p.y[i], p.z[i]) * inv_a);
      const double values[9] = {f.n.x(), f.n.y(), f.n.z(), f.e1.x(), f.e1.y(), f.e1.z(), f.e2.x(), f.e2.y(), f.e2.z()};
      for (int c = 0; c < 9; ++c) frame[c][l] = values[c];
    }
    Lanes axes[9];
    for (int c = 0; c < 9; ++c) std::memcpy(&axes[c], frame[c], sizeof(Lanes));
    const Lanes &nx = axes[0], &ny = axes[1], &nz = axes[2], &e1x = axes[3], &e1y = axes[4], &e1z = axes[5],
                &e2x = axes[6], &e2y = axes[7], &e2z = axes[8];
    for (LaneArray* array : {&xj, &yj, &zj, &xi, &eta, &w, &gx, &gy, &gz}) array->resize(samples);
    for (int l = 0; l < lane_count; ++l) {
      // A lane's samples beyond its count: the particle itself (tangent
      // coordinates zero) with weight zero.
      for (std::size_t k = 0; k < count[l]; ++k) {
        const std::size_t j = g.index[start[l] + k];
        xj[k][l] = p.x[j] * inv_a, yj[k][l] = p.y[j] * inv_a, zj[k][l] = p.z[j] * inv_a;
        w[k][l] = g.w[start[l] + k];
      }
      for (std::size_t k = count[l]; k < samples; ++k) {
        xj[k][l] = frame[0][l], yj[k][l] = frame[1][l], zj[k][l] = frame[2][l];
        w[k][l] = 0.0;
      }
    }
    for (std::size_t k = 0; k < samples; ++k) {
      const Lanes dx = xj[k] - nx, dy = yj[k] - ny, dz = zj[k] - nz;
      xi[k] = (dx * e1x + dy * e1y + dz * e1z) * inv_s;
      eta[k] = (dx * e2x + dy * e2y + dz * e2z) * inv_s;
    }
    PolynomialFitBatch<Degree, false> fit;
    bool ok[lane_count];
    fit.fit(static_cast<int>(samples), xi.data(), eta.data(), w.data(), ok, fit.xi_term(), fit.eta_term());
    // Fewer samples than terms: singular however the pivots round.
    for (int l = 0; l < lane_count; ++l) ok[l] = ok[l] && count[l] >= static_cast<std::size_t>(fit.terms);
    for (std::size_t k = 0; k < samples; ++k) {
      Lanes along_xi, along_eta;
      fit.sample_weights(xi[k], eta[k], w[k], along_xi, along_eta);
      along_xi *= inv_H;
      along_eta *= inv_H;
      gx[k] = along_xi * e1x + along_eta * e2x;
      gy[k] = along_xi * e1y + along_eta * e2y;
      gz[k] = along_xi * e1z + along_eta * e2z;
    }
    for (int l = 0; l < lane_count; ++l) {
      if (!ok[l]) continue;
      for (std::size_t k = 0; k < count[l]; ++k) {
        g.gx[start[l] + k] = gx[k][l];
        g.gy[start[l] + k] = gy[k][l];
        g.gz[start[l] + k] = gz[k][l];
      }
    }
    for (int l = 0; l < lane_count; ++l)
      if (first + static_cast<std::size_t>(l) < end && !ok[l]) undetermined.push_back(first + l);
  }
}

// batched_gradient_weights<Degree> for a run-time degree (check_gradient_degree()).
inline void batched_gradient_weights_of(int degree, const Particles& p, double radius, double smoothing_length,
                                        PairGeometry& g, std::vector<std::size_t>& undetermined, std::size_t begin,
                                        std::size_t end) {
  if (degree == 1) batched_gradient_weights<1>(p, radius, smoothing_length, g, undetermined, begin, end);
  if (degree == 2) batched_gradient_weights<2>(p, radius, smoothing_length, g, undetermined, begin, end);
  if (degree == 3) batched_gradient_weights<3>(p, radius, smoothing_length, g, undetermined, begin, end);
}

void check_gradient_degree(int degree) {
  if (degree < 1 || degree > 3) throw std::invalid_argument("least-squares gradient: the degree must be 1, 2 or 3");
}

// The particles whose batched fit was not determined: fitted one by one,
// from the requested degree down to the highest one the neighbourhood
// supports.
void fall_back(const Particles& p, double radius, double smoothing_length, int degree, PairGeometry& g,
               const std::vector<std::size_t>& undetermined) {
  FitWorkspace workspace;
  for (std::size_t i : undetermined) {
    ++g.fit_fallbacks;
    fit_one_particle(p, i, radius, smoothing_length, degree - 1, g, workspace);
  }
}

// Owned particles per chunk of pair_and_gradient_weights(): a multiple of
// the batch, its pairs (about 27 each, 36 bytes with their weights) well
// inside the 1 MB second-level cache.
constexpr std::size_t weights_chunk = 32 * lane_count;

} // namespace

void least_squares_gradient_weights(const Particles& p, double radius, double smoothing_length, int degree,
                                    PairGeometry& g, InstructionSet set) {
  const std::size_t pairs = g.pairs();
  // Every entry is written below (a fit's weights or, where no degree is
  // determined, zeros).
  g.gx.resize(pairs);
  g.gy.resize(pairs);
  g.gz.resize(pairs);
  g.fit_fallbacks = 0;
  std::vector<std::size_t> undetermined;
  check_gradient_degree(degree);
  with_instruction_set(set, [&] {
    batched_gradient_weights_of(degree, p, radius, smoothing_length, g, undetermined, 0, p.owned);
  });
  fall_back(p, radius, smoothing_length, degree, g, undetermined);
}

void pair_and_gradient_weights(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                               double radius, double smoothing_length, int degree, PairGeometry& g,
                               std::vector<double>* divergence) {
  if (divergence) divergence->resize(p.owned);
  check_gradient_degree(degree);
  start_pair_pass<false>(p, list, g, nullptr);
  for (auto* weights : {&g.gx, &g.gy, &g.gz}) {
    weights->clear();
    weights->reserve(list.pairs());
  }
  g.fit_fallbacks = 0;
  std::vector<std::size_t> undetermined;
  with_instruction_set(instruction_set_in_use(), [&] {
    for (std::size_t begin = 0; begin < p.owned; begin += weights_chunk) {
      const std::size_t end = std::min(p.owned, begin + weights_chunk);
      pair_pass_over<false>(p, list, kernel, radius, g, nullptr, begin, end);
      // Every entry is written: a fit's weights, or fall_back()'s.
      for (auto* weights : {&g.gx, &g.gy, &g.gz}) weights->resize(g.pairs());
      batched_gradient_weights_of(degree, p, radius, smoothing_length, g, undetermined, begin, end);
      if (divergence) divergence_over(p, g, begin, end, divergence->data());
    }
  });
  fall_back(p, radius, smoothing_length, degree, g, undetermined);
  if (divergence)
    for (std::size_t i : undetermined) divergence_over(p, g, i, i + 1, divergence->data());
}

void least_squares_gradient_weights(const Particles& p, double radius, double smoothing_length, int degree,
                                    PairGeometry& g) {
  least_squares_gradient_weights(p, radius, smoothing_length, degree, g, instruction_set_in_use());
}

void surface_divergence(const Particles& p, const PairGeometry& g, std::vector<double>& divergence) {
  divergence.resize(p.owned);
  divergence_over(p, g, 0, p.owned, divergence.data());
}

std::size_t twice_at_particles(const Particles& p, const PairGeometry& g, double self_weight, double radius,
                               double smoothing_length, int degree,
                               const std::vector<const std::vector<double>*>& fields,
                               std::vector<std::vector<double>>& twiced) {
  twiced.assign(fields.size(), std::vector<double>(p.owned));
  const double inv_s = radius / smoothing_length;
  std::size_t fallbacks = 0;
  with_instruction_set(instruction_set_in_use(), [&] {
    MlsNeighbourhood h[lane_count];
    std::vector<double> weight[lane_count];
    MlsScratch scratch;
    for (std::size_t first = 0; first < p.owned; first += lane_count) {
      const int lanes = static_cast<int>(std::min<std::size_t>(lane_count, p.owned - first));
      for (int l = 0; l < lanes; ++l) {
        // The query and the unit vectors as MlsReconstruction has them
        // (position / a), its tangent coordinates (offsets from the query).
        const std::size_t i = first + static_cast<std::size_t>(l);
        const double qx = p.x[i] / radius, qy = p.y[i] / radius, qz = p.z[i] / radius;
        const TangentFrame frame(Vec3(qx, qy, qz));
        const double e1x = frame.e1.x(), e1y = frame.e1.y(), e1z = frame.e1.z();
        const double e2x = frame.e2.x(), e2y = frame.e2.y(), e2z = frame.e2.z();
        MlsNeighbourhood& n = h[l];
        const std::size_t most = g.start[i + 1] - g.start[i] + 1;
        n.index.resize(most), n.w.resize(most), n.xi.resize(most), n.eta.resize(most);
        n.index[0] = static_cast<std::uint32_t>(i), n.w[0] = self_weight, n.xi[0] = n.eta[0] = 0.0;
        std::size_t m = 1;
        for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) {
          const std::uint32_t j = g.index[k];
          const double dx = p.x[j] / radius - qx, dy = p.y[j] / radius - qy, dz = p.z[j] / radius - qz;
          n.index[m] = j;
          n.w[m] = g.w[k];
          n.xi[m] = (dx * e1x + dy * e1y + dz * e1z) * inv_s;
          n.eta[m] = (dx * e2x + dy * e2y + dz * e2z) * inv_s;
          m += g.w[k] > 0; // a pair at the support's edge (W = 0) is no sample
        }
        n.index.resize(m), n.w.resize(m), n.xi.resize(m), n.eta.resize(m);
      }
      fallbacks += mls_constant_weights(degree, h, lanes, weight, scratch);
      for (int l = 0; l < lanes; ++l) {
        const std::size_t i = first + static_cast<std::size_t>(l);
        for (std::size_t f = 0; f < fields.size(); ++f) {
          const std::vector<double>& values = *fields[f];
          double fitted = 0;
          for (std::size_t t = 0; t < h[l].index.size(); ++t) fitted += weight[l][t] * values[h[l].index[t]];
          twiced[f][i] = 2 * values[i] - fitted;
        }
      }
    }
  });
  return fallbacks;
}

void particle_disorder(const Particles& p, const PairGeometry& g, double w0, double H, double radius,
                       std::vector<double>& deviation, std::vector<double>& moment, std::vector<double>& nearest) {
  if (!g.complete()) throw std::logic_error("particle_disorder: the pair geometry has no c_ij, q_ij");
  deviation.assign(p.owned, 0.0);
  moment.assign(p.owned, 0.0);
  nearest.assign(p.owned, 0.0);
  const double inv_a = 1.0 / radius;
  for (std::size_t i = 0; i < p.owned; ++i) {
    const double xi = p.x[i] * inv_a, yi = p.y[i] * inv_a, zi = p.z[i] * inv_a;
    double sum = p.m[i] / p.h[i] * w0, mx = 0, my = 0, mz = 0, closest = -1;
    for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) {
      const std::size_t j = g.index[k];
      const double Vj = p.m[j] / p.h[j], c = g.cos_angle[k], q = g.dw_over_sin[k];
      sum += Vj * g.w[k];
      mx += Vj * q * (c * xi - p.x[j] * inv_a);
      my += Vj * q * (c * yi - p.y[j] * inv_a);
      mz += Vj * q * (c * zi - p.z[j] * inv_a);
      closest = std::max(closest, c);
    }
    deviation[i] = sum - 1.0;
    moment[i] = H * std::sqrt(mx * mx + my * my + mz * mz);
    nearest[i] = closest > -1 ? radius * std::acos(std::min(closest, 1.0)) : 0.0;
  }
}

namespace {

// The default scheme's force: -g sum_j g_ij (f_j - f_i) for f = h + hs, and
// with 'Vorticity' the velocity gradient G(b, c) = sum_j g_ij,b (u_j - u_i)_c
// beside it (the relative vorticity n . curl). Streams the weights and the
// indices, none of the other pair geometry: pair_forces()'s general loop
// reads it all, at about seven times the cost; the sums are its own, in the
// same order, so the results are the same to the bit.
template <bool Vorticity>
void least_squares_forces(const Particles& p, const PairGeometry& g, double gravity, const double* bottom,
                          double inv_a, PairForces& out) {
  for (std::size_t i = 0; i < p.owned; ++i) {
    const double hi = p.h[i], bi = bottom ? bottom[i] : 0.0;
    double lx = 0, ly = 0, lz = 0;
    double G[9] = {};
    for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) {
      const std::size_t j = g.index[k];
      const double df = p.h[j] - hi + (bottom ? bottom[j] - bi : 0.0);
      lx += g.gx[k] * df;
      ly += g.gy[k] * df;
      lz += g.gz[k] * df;
      if constexpr (Vorticity) {
        const double gb[3] = {g.gx[k], g.gy[k], g.gz[k]};
        const double du[3] = {p.u[j] - p.u[i], p.v[j] - p.v[i], p.w[j] - p.w[i]};
        for (int b = 0; b < 3; ++b)
          for (int c = 0; c < 3; ++c) G[3 * b + c] += gb[b] * du[c];
      }
    }
    const Eigen::Vector3d n(p.x[i] * inv_a, p.y[i] * inv_a, p.z[i] * inv_a);
    Eigen::Vector3d a = -gravity * Eigen::Vector3d(lx, ly, lz);
    a -= a.dot(n) * n; // tangent to round-off
    out.ax[i] = a.x();
    out.ay[i] = a.y();
    out.az[i] = a.z();
    if constexpr (Vorticity) out.zeta[i] = n.x() * (G[5] - G[7]) + n.y() * (G[6] - G[2]) + n.z() * (G[1] - G[3]);
  }
}

} // namespace

void pair_forces(const Particles& p, const PairGeometry& g,
                 const ForceSettings& s, double radius, PairForces& out) {
  out.ax.assign(p.owned, 0.0);
  out.ay.assign(p.owned, 0.0);
  out.az.assign(p.owned, 0.0);
  if (s.want_vorticity) out.zeta.assign(p.owned, 0.0);
  const bool viscous_any = s.viscosity_alpha > 0 || s.viscosity_beta > 0;
  const bool balsara = viscous_any && s.viscosity_switch == ViscositySwitch::balsara;
  const bool reconstruct = viscous_any && s.viscosity_switch == ViscositySwitch::reconstruction;
  const bool have_b = balsara && s.balsara && s.balsara->size() >= p.size();
  const bool have_g = reconstruct && s.velocity_gradient && s.velocity_gradient->size() >= 9 * p.size();
  const bool need_gradient = s.want_vorticity || balsara || reconstruct;
  const double* bottom = s.bottom && s.bottom->size() >= p.size() ? s.bottom->data() : nullptr;
  if (balsara) out.balsara.assign(p.owned, 1.0);
  if (reconstruct) out.velocity_gradient.assign(9 * p.owned, 0.0);
  const double inv_a = 1.0 / radius;
  const bool corrected = s.gradient == PressureGradient::corrected;
  const bool least_squares = s.gradient == PressureGradient::least_squares;
  if (least_squares && g.gx.size() != g.pairs())
    throw std::logic_error("pair_forces: the least-squares gradient weights are not computed");
  const bool viscous = s.viscosity_alpha > 0 || s.viscosity_beta > 0;
  const double H = s.smoothing_length, eps_h2 = 0.01 * H * H;
  const bool contact = s.contact_radius > 0 && s.contact_strength > 0;
  const double cos_contact = std::cos(s.contact_radius / radius);
  // -g m_j Phi'(r) t_ij with Phi' = -3 C (1 - r/r_c)^2 / (r_c H^2).
  const double contact_scale = 3.0 * s.contact_strength / (s.contact_radius * H * H);
  if (least_squares && !balsara && !reconstruct && !viscous && !contact) {
    // The default scheme: the loop of least_squares_forces(), compiled
    // without the velocity gradient for the steps that do not want it.
    if (s.want_vorticity) least_squares_forces<true>(p, g, s.gravity, bottom, inv_a, out);
    else least_squares_forces<false>(p, g, s.gravity, bottom, inv_a, out);
    return;
  }
  if (!g.complete()) throw std::logic_error("pair_forces: the pair geometry has no c_ij, q_ij (complete_pair_geometry)");
  for (std::size_t i = 0; i < p.owned; ++i) {
    const double xi = p.x[i] * inv_a, yi = p.y[i] * inv_a, zi = p.z[i] * inv_a;
    const double hi = p.h[i], ci = std::sqrt(s.gravity * hi);
    const double bi = bottom ? bottom[i] : 0.0;
    // Sums over j: symmetric gradient (sx), corrected numerator (bx), the
    // renormalisation matrix M (upper triangle), viscosity (vx) and the
    // uncorrected velocity gradient T for the vorticity.
    double sx = 0, sy = 0, sz = 0, bx = 0, by = 0, bz = 0, vx = 0, vy = 0, vz = 0;
    double mxx = 0, mxy = 0, mxz = 0, myy = 0, myz = 0, mzz = 0;
    Eigen::Matrix3d T = Eigen::Matrix3d::Zero();
    // Least squares: the gradient of h + hs (lx) and the velocity gradient
    // GL(b, c) = d u_c / d x_b, both from the weights g_ij.
    double lx = 0, ly = 0, lz = 0;
    Eigen::Matrix3d GL = Eigen::Matrix3d::Zero();
    for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) {
      const double q = g.dw_over_sin[k];
      const std::size_t j = g.index[k];
      const double c = g.cos_angle[k];
      const double xj = p.x[j] * inv_a, yj = p.y[j] * inv_a, zj = p.z[j] * inv_a;
      const double ex = c * xi - xj, ey = c * yi - yj, ez = c * zi - zj; // grad_i W_ij = q e
      // V_j only for the SPH sums: the least-squares path does not divide per pair.
      const double mj = p.m[j], Vj = least_squares ? 0.0 : mj / p.h[j];
      if (least_squares) {
        const double df = p.h[j] - hi + (bottom ? bottom[j] - bi : 0.0);
        lx += g.gx[k] * df; ly += g.gy[k] * df; lz += g.gz[k] * df;
        if (need_gradient)
          GL.noalias() += Eigen::Vector3d(g.gx[k], g.gy[k], g.gz[k]) *
                          Eigen::RowVector3d(p.u[j] - p.u[i], p.v[j] - p.v[i], p.w[j] - p.w[i]);
      }
      if (!least_squares && (corrected || need_gradient)) {
        // M = sum_j V_j d_ij (x) grad_i W_ij with d_ij = -a e_ij (the tangent
        // projection of X_j - X_i): M = -a sum_j V_j q e e^T, SPD since q < 0.
        const double f = -radius * Vj * q;
        mxx += f * ex * ex; mxy += f * ex * ey; mxz += f * ex * ez;
        myy += f * ey * ey; myz += f * ey * ez; mzz += f * ez * ez;
      }
      if (corrected) {
        // The free surface h + hs, differenced.
        const double f = Vj * (p.h[j] - hi + (bottom ? bottom[j] - bi : 0.0)) * q;
        bx += f * ex; by += f * ey; bz += f * ez;
      } else if (!least_squares) {
        // grad of the summation depth, plus the difference form for hs.
        const double f = (mj + (bottom ? Vj * (bottom[j] - bi) : 0.0)) * q;
        sx += f * ex; sy += f * ey; sz += f * ez;
      }
      if (contact && c > cos_contact) {
        const double r = radius * std::acos(std::min(c, 1.0)); // rare; close pairs only
        const double gap = 1.0 - r / s.contact_radius;
        if (gap > 0) {
          const double sn = std::sqrt(std::max(0.0, 1.0 - c * c));
          // Repulsion along t_ij = e_ij / s; accumulated into the viscous sum,
          // which is subtracted: f < 0 pushes i away from j.
          const double f = sn > 0 ? -s.gravity * mj * contact_scale * gap * gap / sn : 0.0;
          vx += f * ex; vy += f * ey; vz += f * ez;
        }
      }
      if (viscous || need_gradient) {
        const double dux = p.u[i] - p.u[j], duy = p.v[i] - p.v[j], duz = p.w[i] - p.w[j];
        if (viscous) {
          const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], dz = p.z[i] - p.z[j];
          double approach = dux * dx + duy * dy + duz * dz;
          if (approach < 0 && have_g) {
            // u_ij - (G_i + G_j)^T x_ij / 2, projected on x_ij.
            const double* Gi = &(*s.velocity_gradient)[9 * i];
            const double* Gj = &(*s.velocity_gradient)[9 * j];
            double rx = 0, ry = 0, rz = 0;
            for (int b = 0; b < 3; ++b) {
              const double xb = b == 0 ? dx : (b == 1 ? dy : dz);
              rx += (Gi[3 * b] + Gj[3 * b]) * xb;
              ry += (Gi[3 * b + 1] + Gj[3 * b + 1]) * xb;
              rz += (Gi[3 * b + 2] + Gj[3 * b + 2]) * xb;
            }
            const double limited = (dux - 0.5 * rx) * dx + (duy - 0.5 * ry) * dy + (duz - 0.5 * rz) * dz;
            approach = limited < 0 ? std::max(approach, limited) : 0.0;
          }
          if (approach < 0) {
            const double mu = H * approach / (dx * dx + dy * dy + dz * dz + eps_h2);
            const double cbar = 0.5 * (ci + std::sqrt(s.gravity * p.h[j]));
            double pi_ij = (-s.viscosity_alpha * cbar * mu + s.viscosity_beta * mu * mu) / (0.5 * (hi + p.h[j]));
            if (have_b) pi_ij *= 0.5 * ((*s.balsara)[i] + (*s.balsara)[j]);
            const double f = mj * pi_ij * q;
            vx += f * ex; vy += f * ey; vz += f * ez;
          }
        }
        if (need_gradient && !least_squares) {
          const Eigen::Vector3d grad(q * ex, q * ey, q * ez);
          T.noalias() += (Vj * grad) * Eigen::RowVector3d(-dux, -duy, -duz);
        }
      }
    }
    const Eigen::Vector3d n(xi, yi, zi);
    Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
    if (!least_squares && (corrected || need_gradient)) {
      // M has n in its null space; adding n n^T makes it invertible without
      // changing its action on tangent vectors.
      Eigen::Matrix3d M;
      M << mxx, mxy, mxz, mxy, myy, myz, mxz, myz, mzz;
      L = (M + n * n.transpose()).inverse();
    }
    Eigen::Vector3d a;
    if (least_squares) a = -s.gravity * Eigen::Vector3d(lx, ly, lz);
    else if (corrected) a = -s.gravity * (L * Eigen::Vector3d(bx, by, bz));
    else a = -s.gravity * Eigen::Vector3d(sx, sy, sz);
    a -= Eigen::Vector3d(vx, vy, vz);
    a -= a.dot(n) * n; // tangent to round-off
    out.ax[i] = a.x();
    out.ay[i] = a.y();
    out.az[i] = a.z();
    if (need_gradient) {
      const Eigen::Matrix3d G = least_squares ? GL : Eigen::Matrix3d(L * T); // G_bc ~ d u_c / d x_b
      const double zeta = n.x() * (G(1, 2) - G(2, 1)) + n.y() * (G(2, 0) - G(0, 2)) + n.z() * (G(0, 1) - G(1, 0));
      if (s.want_vorticity) out.zeta[i] = zeta;
      if (balsara) {
        // Surface divergence: the trace of G restricted to the tangent plane.
        const double div = G.trace() - n.dot(G * n);
        out.balsara[i] = std::abs(div) / (std::abs(div) + std::abs(zeta) + 1e-4 * ci / H);
      }
      if (reconstruct)
        for (int b = 0; b < 3; ++b)
          for (int c = 0; c < 3; ++c) out.velocity_gradient[9 * i + 3 * b + c] = G(b, c);
    }
  }
}

} // namespace sphsw
