#include "solver/approximation/mls_reconstruction.hpp"

#include "solver/base/geometry.hpp"
#include "solver/base/instruction_set.hpp"
#include "solver/approximation/local_polynomial_fit.hpp"
#include "solver/approximation/polynomial_fit_batch.hpp"

#include <algorithm>
#include <cmath>

namespace sphsw {

MlsReconstruction::MlsReconstruction(const std::vector<Vec3>& unit_points, const SphericalKernel& kernel,
                                     double radius, double smoothing_length, int degree)
    : points_(unit_points), kernel_(kernel), radius_(radius), smoothing_length_(smoothing_length),
      degree_(degree), search_(unit_points, kernel.support() / radius) {}

void MlsReconstruction::mark_support(const Vec3& q, std::vector<char>& mark) const {
  search_.for_each_within(q, kernel_.support() / radius_, [&](std::size_t j) { mark[j] = 1; });
}

namespace {
// The chords |p_j - q| and the tangent coordinates of the offsets d_j =
// p_j - q in q's frame, scaled by inv_s. Restricted parameters: with six
// arrays the run-time alias checks GCC would need exceed its limit, and the
// loop would stay scalar.
void chords_and_tangent_coordinates(const double* __restrict dx, const double* __restrict dy,
                                    const double* __restrict dz, std::size_t m, const TangentFrame& frame,
                                    double inv_s, double* __restrict chord, double* __restrict xi,
                                    double* __restrict eta) {
  const double e1x = frame.e1.x(), e1y = frame.e1.y(), e1z = frame.e1.z();
  const double e2x = frame.e2.x(), e2y = frame.e2.y(), e2z = frame.e2.z();
  for (std::size_t k = 0; k < m; ++k) {
    chord[k] = std::sqrt(dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k]);
    xi[k] = (dx[k] * e1x + dy[k] * e1y + dz[k] * e1z) * inv_s;
    eta[k] = (dx[k] * e2x + dy[k] * e2y + dz[k] * e2z) * inv_s;
  }
}
} // namespace

void MlsReconstruction::candidates(const Vec3& q, Neighbourhood& out) const {
  // The candidates and their offsets p_j - q from the search, then their
  // distances, kernel values and tangent coordinates in loops over
  // contiguous arrays (no branch but the rare asin), then those with a
  // positive weight compacted, in the search's order.
  // candidate_ and the offsets are sized by their largest use (the search
  // appends without clearing them); m says how many this query has.
  const std::vector<std::uint32_t>& candidate = candidate_;
  const std::vector<double>&ox = offset_x_, &oy = offset_y_, &oz = offset_z_;
  const std::size_t m =
      search_.append_within(q, kernel_.support() / radius_, candidate_, offset_x_, offset_y_, offset_z_, 0);
  const TangentFrame frame(q);
  const double inv_s = radius_ / smoothing_length_;
  std::vector<double>& arc = arc_;
  arc.resize(m);
  for (auto* a : {&out.w, &out.xi, &out.eta}) a->resize(m);
  chords_and_tangent_coordinates(ox.data(), oy.data(), oz.data(), m, frame, inv_s, arc.data(), out.xi.data(),
                                 out.eta.data());
  // The angles by the series when every chord is in its range, else by asin.
  double* angle = arc.data();
  const bool in_series = std::all_of(angle, angle + m, chord_in_series_range);
  if (in_series)
    for (std::size_t k = 0; k < m; ++k) angle[k] = central_angle_from_chord_series(angle[k]);
  else
    for (std::size_t k = 0; k < m; ++k) angle[k] = central_angle_from_chord(angle[k]);
  for (std::size_t k = 0; k < m; ++k) arc[k] *= radius_;
  kernel_.values(arc.data(), out.w.data(), m);
  // The search's chord test leaves only candidates inside the support, so
  // nearly always every weight is positive and nothing is compacted (that
  // loop, a store per array and candidate, was a fifth of the MLS cost).
  if (std::all_of(out.w.begin(), out.w.end(), [](double x) { return x > 0; })) {
    out.index.assign(candidate.begin(), candidate.begin() + static_cast<std::ptrdiff_t>(m));
    return;
  }
  out.index.resize(m);
  std::size_t n = 0;
  for (std::size_t k = 0; k < m; ++k) {
    out.index[n] = candidate[k];
    out.w[n] = out.w[k];
    out.xi[n] = out.xi[k];
    out.eta[n] = out.eta[k];
    n += out.w[k] > 0;
  }
  for (auto* a : {&out.w, &out.xi, &out.eta}) a->resize(n);
  out.index.resize(n);
}

void MlsReconstruction::weights_at(const std::vector<Vec3>& queries, const WeightsVisitor& visit) const {
  with_instruction_set(instruction_set_in_use(), [&] {
    Neighbourhood h[lane_count];
    std::vector<double> weight[lane_count];
    MlsScratch scratch;
    for (std::size_t first = 0; first < queries.size(); first += lane_count) {
      const int lanes = static_cast<int>(std::min<std::size_t>(lane_count, queries.size() - first));
      for (int l = 0; l < lanes; ++l) candidates(queries[first + static_cast<std::size_t>(l)], h[l]);
      fallbacks_ += mls_constant_weights(degree_, h, lanes, weight, scratch);
      for (int l = 0; l < lanes; ++l) visit(first + static_cast<std::size_t>(l), h[l].index, weight[l]);
    }
  });
}

bool MlsReconstruction::weights(const Vec3& q, std::vector<std::uint32_t>& index,
                                std::vector<double>& weight) const {
  bool found = false;
  weights_at({q}, [&](std::size_t, const std::vector<std::uint32_t>& i, const std::vector<double>& wt) {
    index = i;
    weight = wt;
    found = !i.empty();
  });
  return found;
}

void MlsReconstruction::twice(const std::vector<std::vector<double>*>& fields, const std::vector<char>* only) const {
  std::vector<std::vector<double>> fitted(fields.size(), std::vector<double>(points_.size(), 0.0));
  std::vector<std::size_t> at;
  std::vector<Vec3> queries;
  for (std::size_t j = 0; j < points_.size(); ++j)
    if (!only || (*only)[j]) {
      at.push_back(j);
      queries.push_back(points_[j]);
    }
  // Never empty: j is in its own support.
  weights_at(queries, [&](std::size_t q, const std::vector<std::uint32_t>& index, const std::vector<double>& weight) {
    for (std::size_t f = 0; f < fields.size(); ++f) {
      double s = 0;
      for (std::size_t t = 0; t < index.size(); ++t) s += weight[t] * (*fields[f])[index[t]];
      fitted[f][at[q]] = s;
    }
  });
  for (std::size_t f = 0; f < fields.size(); ++f)
    for (std::size_t j = 0; j < points_.size(); ++j)
      if (!only || (*only)[j]) (*fields[f])[j] = 2 * (*fields[f])[j] - fitted[f][j];
}

} // namespace sphsw
