#include "solver/sph/diffusion.hpp"

namespace sphsw {

void surface_laplacian(const Particles& p, const PairGeometry& g, const std::vector<double>& f,
                       std::vector<double>& laplacian) {
  laplacian.resize(p.owned);
  for (std::size_t i = 0; i < p.owned; ++i) {
    double sum = 0;
    for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) sum += g.lap[k] * (f[g.index[k]] - f[i]);
    laplacian[i] = sum;
  }
}

void add_velocity_diffusion(const Particles& p, const PairGeometry& g, double nu, double radius,
                            std::vector<double>& ax, std::vector<double>& ay, std::vector<double>& az) {
  const double inv_a = 1.0 / radius;
  for (std::size_t i = 0; i < p.owned; ++i) {
    double lu = 0, lv = 0, lw = 0;
    for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) {
      const std::size_t j = g.index[k];
      lu += g.lap[k] * (p.u[j] - p.u[i]);
      lv += g.lap[k] * (p.v[j] - p.v[i]);
      lw += g.lap[k] * (p.w[j] - p.w[i]);
    }
    // For tangent u the normal part n . lap_s u_cart is -(2 / a) div_s u
    // (lap_s of n . u = 0, with lap_s n = -2 n / a^2 and grad_s n = P / a):
    // curvature, not a force along the surface, so only P of it acts.
    const double nx = p.x[i] * inv_a, ny = p.y[i] * inv_a, nz = p.z[i] * inv_a;
    const double normal = lu * nx + lv * ny + lw * nz;
    ax[i] += nu * (lu - normal * nx);
    ay[i] += nu * (lv - normal * ny);
    az[i] += nu * (lw - normal * nz);
  }
}

} // namespace sphsw
