#include "solver/simulation/stability_check.hpp"

#include "solver/base/instruction_set.hpp"
#include "solver/base/simd_lanes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace sphsw {

std::string Instability::text() const {
  char line[512];
  std::snprintf(line, sizeof line, "step %ld, day %.6g: particle %lld: %s = %.6g (%s)", step, day, particle,
                quantity.c_str(), value, rule.c_str());
  return line;
}

namespace {

// The kinds of failure, in the order they are reported: doubles, like every
// field of a Candidate, so that one MPI_Allgather of doubles carries it.
constexpr double not_finite = 0, depth_not_positive = 1, off_sphere = 2, courant_excess = 3, none = 4;

struct Candidate {
  double kind = none, id = 0, value = 0, quantity = 0; // quantity: index into the names below
  double fastest_id = -1, fastest = -1;                // the fastest particle (Courant excess)
};

const char* const quantity_names[] = {"position x", "position y", "position z", "velocity u", "velocity v",
                                      "velocity w", "depth h",    "mass m",     "|X| - a [m]"};

// The drift keeps |X| = a to round-off: 1e-9 relative (6 mm) is far above
// that and far below any real displacement.
constexpr double sphere_tolerance = 1e-9;

// Whether some owned particle may fail a particle rule: a test on whole
// vectors (the rules' own arithmetic, eight particles at a time), so that a
// run that passes (every step of every sound run) does not pay for the
// one-by-one search and its branches.
bool some_particle_may_fail(const Particles& p, bool momentum, double a) {
  const double* values[] = {p.x.data(), p.y.data(), p.z.data(), p.u.data(),
                            p.v.data(), p.w.data(), p.h.data(), p.m.data()};
  // Padding lanes: a particle that passes every rule, at rest at (a, 0, 0)
  // with depth 1 and no mass.
  const double pad[] = {a, 0, 0, 0, 0, 0, 1, 0};
  bool may_fail = false;
  with_instruction_set(instruction_set_in_use(), [&] {
    // 0 in a lane whose particle passes, positive or NaN where it may fail.
    // Sums and maxima, no selects: GCC 12 lowers a select on a comparison of
    // these 512-bit vectors one lane at a time.
    Lanes failing = broadcast(0.0);
    const Lanes zero = broadcast(0.0);
    // Below the least normal double: h <= 0, or a subnormal depth, which
    // only sends the check one by one (and passes there), so that a build
    // flushing subnormals to zero cannot pass h = 0.
    const double least_depth = std::numeric_limits<double>::min();
    auto failing_in = [&](std::size_t first, int lanes) {
      Lanes v[8];
      for (int k = 0; k < 8; ++k) v[k] = load_lanes(values[k], first, lanes, pad[k]);
      // v - v is 0 for a finite v and NaN otherwise.
      Lanes lane = v[0] - v[0];
      for (int k = 1; k < 8; ++k) lane += v[k] - v[k];
      if (momentum) lane += lane_max(least_depth - v[6], zero);
      // off - tol > 0 exactly when off > tol (the difference of two unequal
      // doubles is never 0), and likewise -off - tol.
      const Lanes off = lane_sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / a - 1;
      return lane + lane_max(lane_max(off - sphere_tolerance, -off - sphere_tolerance), zero);
    };
    // Whole batches with the batch size a constant (whole-vector loads, no
    // branch), then the last few.
    const std::size_t whole = p.owned / lane_count * lane_count;
    for (std::size_t first = 0; first < whole; first += lane_count) failing += failing_in(first, lane_count);
    if (whole < p.owned) failing += failing_in(whole, static_cast<int>(p.owned - whole));
    for (int l = 0; l < lane_count; ++l) may_fail = may_fail || failing[l] != 0.0;
  });
  return may_fail;
}

} // namespace

std::optional<Instability> find_instability(const Simulation& sim) {
  const Particles& p = sim.particles();
  const bool momentum = sim.test_case().terms().momentum;
  const double a = earth::radius, g = earth::gravity;
  Candidate mine;
  auto offer = [&](double kind, std::size_t i, int quantity, double value) {
    const double id = static_cast<double>(p.id[i]);
    if (kind < mine.kind || (kind == mine.kind && id < mine.id)) mine = {kind, id, value, double(quantity),
                                                                        mine.fastest_id, mine.fastest};
  };
  const double courant = sim.last_cfl(), target = sim.settings().cfl;
  // last_cfl is global: every rank takes the same branch.
  const bool excess = momentum && sim.steps() > 0 && !(courant <= courant_growth_limit * target);
  // One by one only to name a failing particle, or the fastest one (the
  // Courant rule's report).
  if (excess || some_particle_may_fail(p, momentum, a)) {
    for (std::size_t i = 0; i < p.owned; ++i) {
      const double values[] = {p.x[i], p.y[i], p.z[i], p.u[i], p.v[i], p.w[i], p.h[i], p.m[i]};
      for (int k = 0; k < 8; ++k)
        if (!std::isfinite(values[k])) offer(not_finite, i, k, values[k]);
      if (momentum && !(p.h[i] > 0)) offer(depth_not_positive, i, 6, p.h[i]);
      const double r = std::sqrt(p.x[i] * p.x[i] + p.y[i] * p.y[i] + p.z[i] * p.z[i]);
      if (std::isfinite(r) && !(std::abs(r / a - 1) <= sphere_tolerance)) offer(off_sphere, i, 8, r - a);
      const double speed = std::sqrt(g * std::max(p.h[i], 0.0)) + p.velocity(i).norm();
      if (speed > mine.fastest) {
        mine.fastest = speed;
        mine.fastest_id = static_cast<double>(p.id[i]);
      }
    }
  }
  if (excess && mine.kind == none) mine.kind = courant_excess;
  // Every rank's candidate to every rank: the same choice everywhere.
  const int ranks = sim.ranks();
  std::vector<Candidate> all(static_cast<std::size_t>(ranks));
  static_assert(sizeof(Candidate) == 6 * sizeof(double));
  MPI_Allgather(&mine, 6, MPI_DOUBLE, all.data(), 6, MPI_DOUBLE, sim.settings().communicator);
  const Candidate* worst = &all[0];
  for (const auto& c : all)
    if (c.kind < worst->kind || (c.kind == worst->kind && c.id < worst->id)) worst = &c;
  if (worst->kind == none) return std::nullopt;
  Instability x;
  x.step = sim.steps();
  x.day = sim.time() / earth::day;
  if (worst->kind == courant_excess) {
    const Candidate* fastest = &all[0];
    for (const auto& c : all)
      if (c.fastest > fastest->fastest) fastest = &c;
    x.particle = static_cast<long long>(fastest->fastest_id);
    x.quantity = "Courant number of the step (fastest particle)";
    x.value = courant;
    char rule[160];
    std::snprintf(rule, sizeof rule, "must stay below %g x --cfl %g: a force the step does not resolve",
                  courant_growth_limit, target);
    x.rule = rule;
    return x;
  }
  x.particle = static_cast<long long>(worst->id);
  x.quantity = quantity_names[static_cast<int>(worst->quantity)];
  x.value = worst->value;
  x.rule = worst->kind == not_finite           ? "must be finite"
           : worst->kind == depth_not_positive ? "must be > 0"
                                               : "must be 0: the particle left the sphere";
  return x;
}

} // namespace sphsw
