#include "solver/sph/pair_forces.hpp"

#include "solver/sph/viscosity.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sphsw {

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
  const ArtificialViscosity viscosity(s, p.size());
  const ContactForce contact(s, radius);
  // The switches' inputs for the next evaluation, from this one's velocity gradient.
  const bool balsara = viscosity.on() && s.viscosity_switch == ViscositySwitch::balsara;
  const bool reconstruct = viscosity.on() && s.viscosity_switch == ViscositySwitch::reconstruction;
  const bool need_gradient = s.want_vorticity || balsara || reconstruct;
  const double* bottom = s.bottom && s.bottom->size() >= p.size() ? s.bottom->data() : nullptr;
  if (balsara) out.balsara.assign(p.owned, 1.0);
  if (reconstruct) out.velocity_gradient.assign(9 * p.owned, 0.0);
  const double inv_a = 1.0 / radius;
  const bool corrected = s.gradient == PressureGradient::corrected;
  const bool least_squares = s.gradient == PressureGradient::least_squares;
  if (least_squares && g.gx.size() != g.pairs())
    throw std::logic_error("pair_forces: the least-squares gradient weights are not computed");
  const double H = s.smoothing_length;
  if (least_squares && !viscosity.on() && !contact.on) {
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
      double factor = 0; // of a contact or viscous force along e_ij
      if (contact.on && contact.pair(c, mj, factor)) {
        vx += factor * ex; vy += factor * ey; vz += factor * ez;
      }
      if (viscosity.on() || need_gradient) {
        const double dux = p.u[i] - p.u[j], duy = p.v[i] - p.v[j], duz = p.w[i] - p.w[j];
        if (viscosity.on() && viscosity.pair(p, i, j, dux, duy, duz, ci, q, factor)) {
          vx += factor * ex; vy += factor * ey; vz += factor * ez;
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
