// Benchmark (prints figures; asserts nothing): the pair passes of the
// default scheme one by one, and the cost of a whole step, for W6 at the
// given N (docs/measurements/performance.md explains the columns and the roofline).
//   build/tests/pair_loop_benchmark [N ...]     (default 10242 40962)
//
// Passes, on the state after 5 steps:
//   search    NeighbourList::build from scratch (a list rebuild: the cell
//             grid's candidates tested on the chord, sorted by id);
//   depth     summation_depth: every listed pair (Verlet skin included) is
//             tested on its chord, the pairs inside the support get the
//             kernel and are compacted into the pair geometry;
//   weights   pair_weights: the same pairs and W_ij alone (what the
//             default scheme's steps between outputs compute);
//   lsq       least_squares_gradient_weights, cubic: per particle the
//             normal matrix over its pairs, its factorisation, the weights;
//   sweep     pair_and_gradient_weights: weights and lsq in one sweep,
//             chunk by chunk (what the default scheme's steps run; theirs
//             gives the second half step's divergence too, not timed here);
//   div       surface_divergence (the depth's first half step; the second
//             half's is computed in the step's sweep);
//   force     pair_forces, least-squares gradient (the default);
// and step = Simulation::step, remaps (one per remap_every steps) included.
#include "cases/registry.hpp"
#include "solver/base/instruction_set.hpp"
#include "solver/simulation/simulation.hpp"

#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <unistd.h>

using namespace sphsw;

namespace {
// CPU time of this thread, not wall time: on a shared machine other
// processes' load then does not count against the loops (cache and memory
// bandwidth contention still does; the machine load is printed).
double cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Resident set of this process [bytes], from /proc/self/status.
double resident_bytes() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      double kb = 0;
      in >> kb;
      return kb * 1024;
    }
    std::getline(in, key);
  }
  return 0;
}

// The fastest of three timings of 'reps' calls: the least disturbed by
// other processes sharing the caches and the memory bus.
template <class F> double seconds_per_call(int reps, F&& f) {
  double best = 1e300;
  for (int trial = 0; trial < 3; ++trial) {
    const double t0 = cpu_now();
    for (int r = 0; r < reps; ++r) f();
    best = std::min(best, (cpu_now() - t0) / reps);
  }
  return best;
}
} // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv); // a Simulation communicates, even on one rank
  std::vector<std::size_t> sizes;
  for (int i = 1; i < argc; ++i) {
    char* end = nullptr;
    const unsigned long n = std::strtoul(argv[i], &end, 10);
    if (*end != '\0' || n < 642) {
      std::fprintf(stderr, "pair_loop_benchmark: '%s' is not a particle count >= 642\n", argv[i]);
      MPI_Finalize();
      return 2;
    }
    sizes.push_back(n);
  }
  if (sizes.empty()) sizes = {10242, 40962};
  const auto c = make_case("W6", {});
  std::printf("%8s %6s %11s %9s %9s %9s %9s %9s %9s %9s %9s %10s %10s %9s\n", "N", "nbrs", "list pairs", "search",
              "depth", "weights", "lsq", "sweep", "div", "force", "step", "step", "us/part.", "bytes/");
  std::printf("%8s %6s %11s %9s %9s %9s %9s %9s %9s %9s %9s %10s %10s %9s\n", "", "", "", "Mpair/s", "Mpair/s",
              "Mpair/s", "Mpair/s", "Mpair/s", "Mpair/s", "Mpair/s", "Mpair/s", "s", "step", "particle");
  for (std::size_t n : sizes) {
    const double rss0 = resident_bytes();
    SimulationSettings s;
    s.particles = n;
    Simulation sim(*c, s);
    sim.initialise();
    for (int k = 0; k < 5; ++k) sim.step(sim.stable_time_step()); // warm up, settle the lists
    const double bytes = (resident_bytes() - rss0) / static_cast<double>(n);

    const Particles& p = sim.particles();
    const NeighbourList& list = sim.neighbours();
    PairGeometry g;
    std::vector<double> depth, divergence;
    ForceSettings fs;
    fs.gradient = s.scheme.gradient;
    fs.smoothing_length = sim.smoothing_length();
    fs.viscosity_alpha = s.scheme.viscosity_alpha;
    fs.viscosity_beta = s.scheme.viscosity_beta;
    PairForces forces;
    // Fewer repetitions at large N: each pass is then long enough to time.
    const int reps = std::max(2, static_cast<int>(400000 / n));
    NeighbourList fresh;
    const double search_s = seconds_per_call(
        reps, [&] { fresh.build(p, sim.kernel().support(), s.scheme.skin, earth::radius, false); });
    const double depth_s =
        seconds_per_call(reps, [&] { summation_depth(p, list, sim.kernel(), earth::radius, g, depth); });
    PairGeometry short_form;
    const double weights_s =
        seconds_per_call(reps, [&] { pair_weights(p, list, sim.kernel(), earth::radius, short_form); });
    const double lsq_s = seconds_per_call(
        reps, [&] { least_squares_gradient_weights(p, earth::radius, sim.smoothing_length(), 3, g); });
    PairGeometry swept;
    const double sweep_s = seconds_per_call(reps, [&] {
      pair_and_gradient_weights(p, list, sim.kernel(), earth::radius, sim.smoothing_length(), 3, swept);
    });
    const double div_s = seconds_per_call(reps, [&] { surface_divergence(p, g, divergence); });
    const double force_s = seconds_per_call(reps, [&] { pair_forces(p, g, fs, earth::radius, forces); });
    // Whole steps, a multiple of the remap interval so remaps count at their rate.
    const int steps = s.scheme.remap_every > 0 ? s.scheme.remap_every : 10;
    const double step_s = seconds_per_call(steps, [&] { sim.step(sim.stable_time_step()); });
    const double listed = static_cast<double>(list.pairs()), pairs = static_cast<double>(g.pairs());
    std::printf("%8zu %6.1f %11.0f %9.1f %9.1f %9.1f %9.1f %9.1f %9.1f %9.1f %9.1f %10.4f %10.3f %9.0f\n", n,
                pairs / static_cast<double>(n), listed, listed / search_s / 1e6, listed / depth_s / 1e6,
                listed / weights_s / 1e6, pairs / lsq_s / 1e6, pairs / sweep_s / 1e6,
                pairs / div_s / 1e6, pairs / force_s / 1e6, pairs / step_s / 1e6, step_s,
                step_s / static_cast<double>(n) * 1e6, bytes);
    std::fflush(stdout);
  }
  std::ifstream load("/proc/loadavg");
  std::string l1;
  load >> l1;
  std::printf("(thread CPU time, the fastest of three timings, one rank, instruction set %s; 1-minute load average %s on %u\n"
              " cores. nbrs: pairs inside the support per particle. search, depth, weights: listed pairs (skin included)\n"
              " per second; lsq, sweep, div, force, step:\n"
              " pairs inside the support per second. bytes/particle: resident-set growth over the run's\n"
              " set-up and 5 steps, divided by N. W6, default scheme, after 5 steps.)\n",
              name(instruction_set_in_use()), l1.c_str(), std::max(1u, static_cast<unsigned>(sysconf(_SC_NPROCESSORS_ONLN))));
  MPI_Finalize();
  return 0;
}
