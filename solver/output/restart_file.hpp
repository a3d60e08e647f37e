// The restart: a run file's particles group at its last time, plus the
// group "restart" with what that group lacks for a bitwise continuation
// (ParticleSnapshot: the accelerations of the last force evaluation, the
// vorticity, the inputs of the viscosity switch, the step count).
#pragma once

#include "solver/file_contract/field_file.hpp"
#include "solver/particles/particle_snapshot.hpp"

#include <string>

namespace sphsw {

// Defines and writes the group "restart" of a run file being written.
void write_restart_group(int ncid, const ParticleSnapshot& last);

struct RestartFile {
  ParticleSnapshot state;         // the last time level, global-id order
  format::Attributes attributes;  // the run file's global attributes
};

// Reads the last time level of a run file for a restart. Throws with one
// line naming the file and what is missing.
RestartFile read_restart(const std::string& path);

// Checks a restart's particle state before a run trusts it: ids 0..N-1 once
// each, finite positions on the sphere of 'radius', finite velocities and
// lagged quantities, and for a case with dynamics (momentum) positive,
// finite mass and depth (an advection-only case carries a tracer h >= 0 and
// its mass V h). Throws std::invalid_argument with one line naming the
// file, the particle id, the quantity and its value.
void check_restart_state(const ParticleSnapshot& state, double radius, bool momentum, const std::string& path);

} // namespace sphsw
