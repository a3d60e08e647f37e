// The fastest signal of the owned particles, sqrt(g h) + |u|: what sets the
// step (Simulation::stable_time_step) and measures its Courant number after
// it (Simulation::last_cfl). Two square roots a particle, taken on every
// step twice, so the loop runs on Lanes (eight particles at once,
// simd_lanes.hpp) in the widest instruction set.
#pragma once

#include "solver/particles/particle_arrays.hpp"

namespace sphsw {

// max over the owned particles of sqrt(wave max(h_i, 0)) + |u_i|, 0 if there
// are none; wave = g for a run with momentum, 0 for the wind alone. The
// maximum is exact in any order, so the lanes give the bits of a loop over
// the particles one at a time (with |u| = sqrt((u^2 + v^2) + w^2), Eigen's
// norm of the velocity); a NaN speed is passed over, as std::max does.
double fastest_signal_speed(const Particles& p, double wave);

} // namespace sphsw
