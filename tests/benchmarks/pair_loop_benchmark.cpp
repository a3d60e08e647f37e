// Benchmark (prints figures; asserts nothing): pair interactions per second
// in the depth and force loops, and seconds per step, for W6 at given N.
//   build/tests/pair_loop_benchmark [N ...]     (default 10242 40962)
#include "cases/registry.hpp"
#include "solver/simulation.hpp"

#include <mpi.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <string>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>

using namespace sphsw;
// CPU time of this thread, not wall time: on a shared machine other
// processes' load then does not count against the loops (cache and memory
// bandwidth contention still does; the machine load is printed).
struct CpuClock {
  static double now() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
};

static double seconds_since(double t0) { return CpuClock::now() - t0; }

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv); // a Simulation communicates, even on one rank
  std::vector<std::size_t> sizes;
  for (int i = 1; i < argc; ++i) sizes.push_back(std::strtoul(argv[i], nullptr, 10));
  if (sizes.empty()) sizes = {10242, 40962};
  const auto c = make_case("W6", {});
  std::printf("%8s %10s %12s %14s %14s %12s %14s\n", "N", "neighbours", "list pairs", "depth Mpair/s",
              "force Mpair/s", "s per step", "us/particle-step");
  for (std::size_t n : sizes) {
    SimulationSettings s;
    s.particles = n;
    Simulation sim(*c, s);
    sim.initialise();
    for (int k = 0; k < 5; ++k) sim.step(sim.stable_time_step()); // warm up, settle the lists

    // The two pair loops alone, on the current state.
    const Particles& p = sim.particles();
    const NeighbourList& list = sim.neighbours();
    PairGeometry g;
    std::vector<double> depth;
    ForceSettings fs;
    fs.smoothing_length = sim.smoothing_length();
    fs.viscosity_alpha = s.scheme.viscosity_alpha;
    PairForces forces;
    const int reps = 20;
    auto t0 = CpuClock::now();
    for (int r = 0; r < reps; ++r) summation_depth(p, list, sim.kernel(), earth::radius, g, depth);
    const double depth_s = seconds_since(t0) / reps;
    t0 = CpuClock::now();
    for (int r = 0; r < reps; ++r) pair_forces(p, g, fs, earth::radius, forces);
    const double force_s = seconds_since(t0) / reps;

    const int steps = 20;
    t0 = CpuClock::now();
    for (int k = 0; k < steps; ++k) sim.step(sim.stable_time_step());
    const double step_s = seconds_since(t0) / steps;
    const double listed = static_cast<double>(list.pairs()), pairs = static_cast<double>(g.pairs());
    std::printf("%8zu %10.1f %12.0f %14.1f %14.1f %12.4f %14.3f\n", n, pairs / static_cast<double>(n), listed,
                listed / depth_s / 1e6, pairs / force_s / 1e6, step_s, step_s / static_cast<double>(n) * 1e6);
  }
  std::ifstream load("/proc/loadavg");
  std::string l1;
  load >> l1;
  std::printf("(thread CPU time, one core; 1-minute load average %s on %u cores.\n", l1.c_str(),
              std::max(1u, static_cast<unsigned>(sysconf(_SC_NPROCESSORS_ONLN))));
  std::printf(" neighbours: inside the support. The depth pass visits every listed pair, the\n"
              " Verlet skin included; the force pass only the pairs inside the support. W6 after 5 steps.)\n");
  MPI_Finalize();
  return 0;
}
