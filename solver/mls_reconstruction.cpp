#include "solver/mls_reconstruction.hpp"

#include "solver/geometry.hpp"
#include "solver/local_polynomial_fit.hpp"

#include <cmath>

namespace sphsw {

MlsReconstruction::MlsReconstruction(const std::vector<Vec3>& unit_points, const SphericalKernel& kernel,
                                     double radius, double smoothing_length, int degree)
    : points_(unit_points), kernel_(kernel), radius_(radius), smoothing_length_(smoothing_length),
      degree_(degree), search_(unit_points, kernel.support() / radius) {}

void MlsReconstruction::mark_support(const Vec3& q, std::vector<char>& mark) const {
  search_.for_each_within(q, kernel_.support() / radius_, [&](std::size_t j) { mark[j] = 1; });
}

bool MlsReconstruction::weights(const Vec3& q, std::vector<std::uint32_t>& index,
                                std::vector<double>& weight) const {
  index.clear();
  weight.clear();
  std::vector<double>&w = w_, &xi = xi_, &eta = eta_, &arc = arc_;
  std::vector<std::uint32_t>& candidate = candidate_;
  candidate.clear();
  search_.for_each_within(q, kernel_.support() / radius_,
                          [&](std::size_t j) { candidate.push_back(static_cast<std::uint32_t>(j)); });
  // The candidates' distances, kernel values and tangent coordinates in
  // loops over all of them (no branch but the rare asin), then those with a
  // positive weight compacted, in the search's order.
  const TangentFrame frame(q);
  const double inv_s = radius_ / smoothing_length_;
  const std::size_t m = candidate.size();
  for (auto* a : {&w, &xi, &eta, &arc}) a->resize(m);
  bool beyond_series = false;
  for (std::size_t k = 0; k < m; ++k) {
    const Vec3 d = points_[candidate[k]] - q;
    const double chord = d.norm();
    arc[k] = central_angle_from_chord_series(chord);
    beyond_series = beyond_series || !chord_in_series_range(chord);
    xi[k] = d.dot(frame.e1) * inv_s;
    eta[k] = d.dot(frame.e2) * inv_s;
  }
  if (beyond_series)
    for (std::size_t k = 0; k < m; ++k) arc[k] = central_angle_from_chord((points_[candidate[k]] - q).norm());
  for (std::size_t k = 0; k < m; ++k) arc[k] *= radius_;
  kernel_.values(arc.data(), w.data(), m);
  index.resize(m);
  std::size_t n = 0;
  for (std::size_t k = 0; k < m; ++k) {
    index[n] = candidate[k];
    w[n] = w[k];
    xi[n] = xi[k];
    eta[n] = eta[k];
    n += w[k] > 0;
  }
  index.resize(n);
  w.resize(n);
  xi.resize(n);
  eta.resize(n);
  if (index.empty()) return false;
  weight.assign(index.size(), 0.0);
  for (int order = degree_; order >= 1; --order) {
    const bool solved = with_polynomial_fit<true>(order, workspace_, [&](auto fit) {
      if (!fit.fit(index.size(), xi.data(), eta.data(), w.data())) return false;
      fit.sample_weights(fit.constant_term(), weight.data());
      return true;
    });
    if (!solved) continue;
    if (order < degree_) ++fallbacks_;
    return true;
  }
  ++fallbacks_;
  double total = 0;
  for (double x : w) total += x;
  for (std::size_t k = 0; k < index.size(); ++k) weight[k] = w[k] / total;
  return true;
}

void MlsReconstruction::twice(const std::vector<std::vector<double>*>& fields, const std::vector<char>* only) const {
  std::vector<std::vector<double>> fitted(fields.size(), std::vector<double>(points_.size(), 0.0));
  std::vector<std::uint32_t> index;
  std::vector<double> weight;
  for (std::size_t j = 0; j < points_.size(); ++j) {
    if (only && !(*only)[j]) continue;
    weights(points_[j], index, weight); // never empty: j is in its own support
    for (std::size_t f = 0; f < fields.size(); ++f) {
      double s = 0;
      for (std::size_t t = 0; t < index.size(); ++t) s += weight[t] * (*fields[f])[index[t]];
      fitted[f][j] = s;
    }
  }
  for (std::size_t f = 0; f < fields.size(); ++f)
    for (std::size_t j = 0; j < points_.size(); ++j)
      if (!only || (*only)[j]) (*fields[f])[j] = 2 * (*fields[f])[j] - fitted[f][j];
}

} // namespace sphsw
