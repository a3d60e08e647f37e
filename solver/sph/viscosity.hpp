// The artificial viscosity of a pair (Monaghan's, docs/design/method.md):
//
//   Pi_ij = (-alpha cbar_ij mu_ij + beta mu_ij^2) / hbar_ij   when approaching,
//   mu_ij = H (u_ij . x_ij) / (|x_ij|^2 + 0.01 H^2),
//
// scaled by the Balsara switch (b_i + b_j) / 2, or with the approach
// u_ij . x_ij limited by the midpoint reconstruction of the velocity
// (u_ij - (G_i + G_j)^T x_ij / 2). pair_forces() adds f = m_j Pi_ij q_ij
// along e_ij to the viscous sum, which it subtracts.
#pragma once

#include "solver/particles/particle_arrays.hpp"
#include "solver/sph/pair_forces.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace sphsw {

struct ArtificialViscosity {
  double alpha = 0, beta = 0, gravity = 0;
  double H = 1, eps_h2 = 0.01; // the smoothing length and 0.01 H^2 of mu_ij
  const std::vector<double>* balsara = nullptr;           // b_i, when the switch is Balsara's and given
  const std::vector<double>* velocity_gradient = nullptr; // G_i, for the reconstruction, when given

  ArtificialViscosity(const ForceSettings& s, std::size_t particles)
      : alpha(s.viscosity_alpha), beta(s.viscosity_beta), gravity(s.gravity), H(s.smoothing_length),
        eps_h2(0.01 * s.smoothing_length * s.smoothing_length) {
    if (!on()) return;
    if (s.viscosity_switch == ViscositySwitch::balsara && s.balsara && s.balsara->size() >= particles)
      balsara = s.balsara;
    if (s.viscosity_switch == ViscositySwitch::reconstruction && s.velocity_gradient &&
        s.velocity_gradient->size() >= 9 * particles)
      velocity_gradient = s.velocity_gradient;
  }
  bool on() const { return alpha > 0 || beta > 0; }

  // Whether pair ij (du = u_i - u_j) approaches, and then its factor f with
  // the force f q_ij e_ij; ci = sqrt(g h_i).
  bool pair(const Particles& p, std::size_t i, std::size_t j, double dux, double duy, double duz, double ci,
            double q, double& f) const {
    const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], dz = p.z[i] - p.z[j];
    double approach = dux * dx + duy * dy + duz * dz;
    if (approach < 0 && velocity_gradient) {
      // u_ij - (G_i + G_j)^T x_ij / 2, projected on x_ij.
      const double* Gi = &(*velocity_gradient)[9 * i];
      const double* Gj = &(*velocity_gradient)[9 * j];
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
    if (!(approach < 0)) return false;
    const double hi = p.h[i];
    const double mu = H * approach / (dx * dx + dy * dy + dz * dz + eps_h2);
    const double cbar = 0.5 * (ci + std::sqrt(gravity * p.h[j]));
    double pi_ij = (-alpha * cbar * mu + beta * mu * mu) / (0.5 * (hi + p.h[j]));
    if (balsara) pi_ij *= 0.5 * ((*balsara)[i] + (*balsara)[j]);
    f = p.m[j] * pi_ij * q;
    return true;
  }
};

// The contact force of close pairs (the hard cases' guard against particles
// meeting): a repulsion -g m_j Phi'(r) along t_ij with
// Phi' = -3 C (1 - r/r_c)^2 / (r_c H^2), for r < r_c.
struct ContactForce {
  double radius = 1, contact_radius = 0, gravity = 0, cos_contact = 1, scale = 0;
  bool on = false;

  ContactForce(const ForceSettings& s, double sphere_radius)
      : radius(sphere_radius), contact_radius(s.contact_radius), gravity(s.gravity),
        cos_contact(std::cos(s.contact_radius / sphere_radius)),
        scale(3.0 * s.contact_strength / (s.contact_radius * s.smoothing_length * s.smoothing_length)),
        on(s.contact_radius > 0 && s.contact_strength > 0) {}

  // Whether the pair (c = n_i . n_j) is within r_c, and then its factor f
  // with the force -f e_ij (accumulated into the viscous sum, which is
  // subtracted: f < 0 pushes i away from j).
  bool pair(double c, double mj, double& f) const {
    if (!(c > cos_contact)) return false;
    const double r = radius * std::acos(std::min(c, 1.0)); // rare; close pairs only
    const double gap = 1.0 - r / contact_radius;
    if (!(gap > 0)) return false;
    const double sn = std::sqrt(std::max(0.0, 1.0 - c * c));
    // Repulsion along t_ij = e_ij / s.
    f = sn > 0 ? -gravity * mj * scale * gap * gap / sn : 0.0;
    return true;
  }
};

} // namespace sphsw
