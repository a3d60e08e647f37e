#include "solver/particles/particle_motion.hpp"

#include "solver/base/instruction_set.hpp"
#include "solver/base/small_angle_sine_cosine.hpp"

#include <algorithm>

namespace sphsw {

namespace {

// cos and sin of eight angles: the series, and the library for any lane
// beyond its bound (rare: the turns of a step are small).
SPHSW_LANES_INLINE void sine_cosine(Lanes angle, Lanes& sine, Lanes& cosine) {
  small_angle_sine_cosine(angle, sine, cosine);
  for (int l = 0; l < lane_count; ++l)
    if (!is_small_angle(angle[l])) {
      sine[l] = std::sin(angle[l]);
      cosine[l] = std::cos(angle[l]);
    }
}

} // namespace

void drift_on_great_circles(Particles& p, double dt, double radius) {
  double *x = p.x.data(), *y = p.y.data(), *z = p.z.data(), *u = p.u.data(), *v = p.v.data(), *w = p.w.data();
  with_instruction_set(instruction_set_in_use(), [&] {
    for (std::size_t first = 0; first < p.owned; first += lane_count) {
      // Padding lanes: a particle at rest at (a, 0, 0).
      const int lanes = static_cast<int>(std::min<std::size_t>(lane_count, p.owned - first));
      const LaneComponents X{load_lanes(x, first, lanes, radius), load_lanes(y, first, lanes, 0.0),
                             load_lanes(z, first, lanes, 0.0)};
      const LaneComponents U{load_lanes(u, first, lanes, 0.0), load_lanes(v, first, lanes, 0.0),
                             load_lanes(w, first, lanes, 0.0)};
      const Lanes speed = square_root(dot(U, U));
      Lanes sine, cosine;
      sine_cosine(speed * dt / radius, sine, cosine);
      LaneComponents X_new = X, U_new = U;
      geodesic_drift(X_new, U_new, speed, cosine, sine, radius);
      // A particle at rest stays (e = u / 0 is undefined in its lane).
      const LaneMask moving = speed != 0.0;
      store_lanes(x, first, lanes, moving ? X_new.x : X.x);
      store_lanes(y, first, lanes, moving ? X_new.y : X.y);
      store_lanes(z, first, lanes, moving ? X_new.z : X.z);
      store_lanes(u, first, lanes, moving ? U_new.x : U.x);
      store_lanes(v, first, lanes, moving ? U_new.y : U.y);
      store_lanes(w, first, lanes, moving ? U_new.z : U.z);
    }
  });
}

void kick_velocities(Particles& p, const std::vector<double>& ax, const std::vector<double>& ay,
                     const std::vector<double>& az, const Components& omega, bool coriolis, double dt,
                     double radius) {
  const double *x = p.x.data(), *y = p.y.data(), *z = p.z.data();
  double *u = p.u.data(), *v = p.v.data(), *w = p.w.data();
  with_instruction_set(instruction_set_in_use(), [&] {
    for (std::size_t first = 0; first < p.owned; first += lane_count) {
      const int lanes = static_cast<int>(std::min<std::size_t>(lane_count, p.owned - first));
      const LaneComponents n{load_lanes(x, first, lanes, radius) / radius, load_lanes(y, first, lanes, 0.0) / radius,
                             load_lanes(z, first, lanes, 0.0) / radius};
      LaneComponents U{load_lanes(u, first, lanes, 0.0), load_lanes(v, first, lanes, 0.0),
                       load_lanes(w, first, lanes, 0.0)};
      const Lanes half_turn =
          coriolis ? -2.0 * (omega.x * n.x + omega.y * n.y + omega.z * n.z) * 0.5 * dt : broadcast(0.0);
      Lanes sine, cosine;
      sine_cosine(half_turn, sine, cosine);
      // Rotated in every lane, kept where the turn is not zero.
      const LaneMask turning = half_turn != 0.0;
      const LaneComponents turned = rotate_about_normal(U, n, cosine, sine);
      U = {turning ? turned.x : U.x, turning ? turned.y : U.y, turning ? turned.z : U.z};
      U = {U.x + dt * load_lanes(ax.data(), first, lanes, 0.0), U.y + dt * load_lanes(ay.data(), first, lanes, 0.0),
           U.z + dt * load_lanes(az.data(), first, lanes, 0.0)};
      const LaneComponents turned_again = rotate_about_normal(U, n, cosine, sine);
      U = {turning ? turned_again.x : U.x, turning ? turned_again.y : U.y, turning ? turned_again.z : U.z};
      // Tangent to round-off.
      const Lanes along = dot(U, n);
      store_lanes(u, first, lanes, U.x - along * n.x);
      store_lanes(v, first, lanes, U.y - along * n.y);
      store_lanes(w, first, lanes, U.z - along * n.z);
    }
  });
}

} // namespace sphsw
