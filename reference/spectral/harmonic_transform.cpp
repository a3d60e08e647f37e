#include "reference/spectral/harmonic_transform.hpp"

#include <sharp.h>
#include <sharp_almhelpers.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace sphsw::spectral {

struct HarmonicTransform::LibsharpPlan {
  sharp_geom_info* geometry = nullptr;
  sharp_alm_info* layout = nullptr;
  ~LibsharpPlan() {
    if (layout) sharp_destroy_alm_info(layout);
    if (geometry) sharp_destroy_geom_info(geometry);
  }
};

HarmonicTransform::HarmonicTransform(const Truncation& truncation, RingGrid grid, double radius)
    : truncation_(truncation), grid_(std::move(grid)), radius_(radius), plan_(std::make_unique<LibsharpPlan>()) {
  const int n = static_cast<int>(grid_.nrings());
  std::vector<int> nph(n, static_cast<int>(grid_.nlon)), stride(n, 1);
  std::vector<ptrdiff_t> offset(n);
  std::vector<double> phi0(n, grid_.first_longitude), theta(n), ring_weight(n, 1.0);
  for (int j = 0; j < n; ++j) {
    offset[j] = static_cast<ptrdiff_t>(grid_.index(j, 0));
    theta[j] = std::numbers::pi / 2 - grid_.latitude[j];
    if (!grid_.weight.empty()) ring_weight[j] = grid_.weight[grid_.index(j, 0)];
  }
  sharp_make_geom_info(n, nph.data(), offset.data(), stride.data(), phi0.data(), theta.data(),
                       ring_weight.data(), &plan_->geometry);
  sharp_make_triangular_alm_info(truncation_.T(), truncation_.T(), 1, &plan_->layout);
  if (static_cast<std::size_t>(sharp_alm_count(plan_->layout)) != truncation_.size())
    throw std::logic_error("libsharp triangular layout differs from Truncation");
  colatitude_component_.resize(grid_.size());
  east_component_.resize(grid_.size());
  gradient_part_ = truncation_.zeros();
  curl_part_ = truncation_.zeros();
}

HarmonicTransform::~HarmonicTransform() = default;

void HarmonicTransform::synthesise(const Coefficients& scalar, GridValues& values) const {
  values.resize(grid_.size());
  void* alm[1] = {const_cast<Complex*>(scalar.data())};
  void* map[1] = {values.data()};
  sharp_execute(SHARP_ALM2MAP, 0, alm, map, plan_->geometry, plan_->layout, SHARP_DP, nullptr, nullptr);
}

void HarmonicTransform::analyse(const GridValues& values, Coefficients& scalar) const {
  if (grid_.weight.empty()) throw std::logic_error("analysis needs a grid with quadrature weights");
  scalar.resize(truncation_.size());
  void* alm[1] = {scalar.data()};
  void* map[1] = {const_cast<double*>(values.data())};
  sharp_execute(SHARP_MAP2ALM, 0, alm, map, plan_->geometry, plan_->layout, SHARP_DP, nullptr, nullptr);
}

void HarmonicTransform::synthesise_wind(const Coefficients& vorticity, const Coefficients& divergence,
                                        GridValues& east, GridValues& north) const {
  for (std::size_t i = 0; i < truncation_.size(); ++i) {
    const double L = truncation_.laplacian_eigenvalue(i);
    const double scale = L > 0 ? -radius_ / std::sqrt(L) : 0.0; // l = 0 carries no wind
    gradient_part_[i] = scale * divergence[i];
    curl_part_[i] = scale * vorticity[i];
  }
  void* alm[2] = {gradient_part_.data(), curl_part_.data()};
  void* map[2] = {colatitude_component_.data(), east_component_.data()};
  sharp_execute(SHARP_ALM2MAP, 1, alm, map, plan_->geometry, plan_->layout, SHARP_DP, nullptr, nullptr);
  east.resize(grid_.size());
  north.resize(grid_.size());
  for (std::size_t k = 0; k < grid_.size(); ++k) {
    east[k] = east_component_[k];
    north[k] = -colatitude_component_[k]; // colatitude points south
  }
}

void HarmonicTransform::analyse_divergence_curl(const GridValues& east, const GridValues& north,
                                                Coefficients& divergence, Coefficients& curl) const {
  if (grid_.weight.empty()) throw std::logic_error("analysis needs a grid with quadrature weights");
  for (std::size_t k = 0; k < grid_.size(); ++k) {
    east_component_[k] = east[k];
    colatitude_component_[k] = -north[k];
  }
  void* alm[2] = {gradient_part_.data(), curl_part_.data()};
  void* map[2] = {colatitude_component_.data(), east_component_.data()};
  sharp_execute(SHARP_MAP2ALM, 1, alm, map, plan_->geometry, plan_->layout, SHARP_DP, nullptr, nullptr);
  divergence.resize(truncation_.size());
  curl.resize(truncation_.size());
  for (std::size_t i = 0; i < truncation_.size(); ++i) {
    const double scale = -std::sqrt(truncation_.laplacian_eigenvalue(i)) / radius_;
    divergence[i] = scale * gradient_part_[i];
    curl[i] = scale * curl_part_[i];
  }
}

} // namespace sphsw::spectral
