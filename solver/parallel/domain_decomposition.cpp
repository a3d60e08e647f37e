#include "solver/parallel/domain_decomposition.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace sphsw {

std::uint64_t hilbert_index(const Vec3& point, int bits) {
  // Skilling's transform (AIP Conf. Proc. 707, 381, 2004): the axes are
  // turned into the "transposed" Hilbert index in place, then its bits are
  // interleaved.
  constexpr int n = 3;
  std::uint32_t X[n];
  const double scale = static_cast<double>((1u << bits) - 1);
  for (int i = 0; i < n; ++i)
    X[i] = static_cast<std::uint32_t>(std::clamp(0.5 * (point[i] + 1.0), 0.0, 1.0) * scale + 0.5);
  const std::uint32_t M = 1u << (bits - 1);
  for (std::uint32_t Q = M; Q > 1; Q >>= 1) { // inverse undo
    const std::uint32_t P = Q - 1;
    for (int i = 0; i < n; ++i) {
      if (X[i] & Q) {
        X[0] ^= P;
      } else {
        const std::uint32_t t = (X[0] ^ X[i]) & P;
        X[0] ^= t;
        X[i] ^= t;
      }
    }
  }
  for (int i = 1; i < n; ++i) X[i] ^= X[i - 1]; // Gray encode
  std::uint32_t t = 0;
  for (std::uint32_t Q = M; Q > 1; Q >>= 1)
    if (X[n - 1] & Q) t ^= Q - 1;
  for (int i = 0; i < n; ++i) X[i] ^= t;
  std::uint64_t h = 0;
  for (int b = bits - 1; b >= 0; --b)
    for (int i = 0; i < n; ++i) h = (h << 1) | ((X[i] >> b) & 1u);
  return h;
}

DomainDecomposition::DomainDecomposition(double cell_angle, int ranks)
    : cells_(cell_angle), ranks_(ranks), halo_angle_(cell_angle) {
  if (ranks < 1) throw std::invalid_argument("domain decomposition: at least one rank is needed");
  const std::size_t cells = cells_.cell_count();
  std::vector<std::uint64_t> key(cells);
  for (std::size_t c = 0; c < cells; ++c) key[c] = hilbert_index(cells_.cell_centre(c));
  curve_order_.resize(cells);
  std::iota(curve_order_.begin(), curve_order_.end(), 0);
  std::stable_sort(curve_order_.begin(), curve_order_.end(),
                   [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  curve_position_.resize(cells);
  for (std::size_t k = 0; k < cells; ++k) curve_position_[curve_order_[k]] = k;
  cell_radius_.resize(cells);
  for (std::size_t c = 0; c < cells; ++c) cell_radius_[c] = cells_.cell_radius(c);
  balance(std::vector<std::int64_t>(cells, 1));
}

void DomainDecomposition::balance(const std::vector<std::int64_t>& weight) {
  const std::size_t cells = cells_.cell_count();
  if (weight.size() != cells) throw std::invalid_argument("domain decomposition: one weight per cell is needed");
  const std::int64_t total = std::accumulate(weight.begin(), weight.end(), std::int64_t{0});
  owner_.assign(cells, 0);
  if (total <= 0) return;
  // A cell goes to the rank whose share [r W/P, (r+1) W/P) holds the
  // midpoint of the cell's weight along the curve: integers, no round-off.
  std::int64_t before = 0;
  for (std::size_t k = 0; k < cells; ++k) {
    const std::size_t c = curve_order_[k];
    // (2 W + w) P < 2^63 for any W below 10^15 particles and P below 10^3.
    const std::int64_t mid2 = 2 * before + weight[c];
    owner_[c] = static_cast<int>(std::min<std::int64_t>(ranks_ - 1, mid2 * ranks_ / (2 * total)));
    before += weight[c];
  }
  // A point of cell c is within cell_radius(c) of its centre, so every point
  // within the ghost depth of it lies within depth + radius of the centre.
  interior_.assign(cells, 1);
  for (std::size_t c = 0; c < cells; ++c)
    cells_.for_each_cell_in_cap(cells_.cell_centre(c), halo_angle_ + cell_radius_[c], [&](std::size_t other) {
      if (owner_[other] != owner_[c]) interior_[c] = 0;
    });
}

} // namespace sphsw
