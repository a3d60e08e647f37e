// The parallel parts, run under mpiexec at 1, 2 and 4 ranks (ctest): every
// rank also computes the serial answer on MPI_COMM_SELF, and the parallel
// answer must equal it bit for bit. Bitwise equality is the tolerance: the
// design (neighbours in global-id order, integer reductions) makes the
// floating-point operations themselves independent of the decomposition, so
// any difference at all is a bug, not round-off.
#include "solver/parallel/domain_decomposition.hpp"
#include "solver/neighbours/neighbour_grid.hpp"
#include "solver/parallel/particle_exchange.hpp"
#include "solver/point_sets/quasi_uniform_points.hpp"
#include "cases/registry.hpp"
#include "solver/parallel/reproducible_sum.hpp"
#include "solver/simulation/simulation.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <numeric>
#include <random>
#include <set>

using namespace sphsw;

namespace {

int world_rank() {
  int r;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
int world_size() {
  int n;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same_bits(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += !same_bits(a[i], b[i]);
  EXPECT_EQ(differ, 0u) << what << ": " << differ << " of " << a.size() << " values differ";
}

} // namespace

TEST(ReproducibleSum, IndependentOfOrderAndOfTheSplitOverRanks) {
  // Terms spanning 40 orders of magnitude, of both signs, where a naive sum
  // depends on the order.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(-1, 1);
  std::uniform_int_distribution<int> exponent(-60, 60);
  std::vector<double> all(5000);
  for (double& t : all) t = std::ldexp(mantissa(rng), exponent(rng));
  const double serial = reproducible_sums({all}, MPI_COMM_SELF)[0];
  std::vector<double> reversed(all.rbegin(), all.rend());
  EXPECT_TRUE(same_bits(serial, reproducible_sums({reversed}, MPI_COMM_SELF)[0]));
  // Each rank takes every size-th term, in shuffled order.
  std::vector<double> mine;
  for (std::size_t i = world_rank(); i < all.size(); i += world_size()) mine.push_back(all[i]);
  std::shuffle(mine.begin(), mine.end(), rng);
  EXPECT_TRUE(same_bits(serial, reproducible_sums({mine}, MPI_COMM_WORLD)[0]));
  // And it is a good sum: exact for integers that cancel in double arithmetic.
  const std::vector<double> cancelling = {1e16, 1.0, -1e16, 1.0};
  EXPECT_EQ(reproducible_sums({cancelling}, MPI_COMM_SELF)[0], 2.0);
  // Terms whose scaled integers pass 2^63 (here 2^95 + 2^43 and -2^95, the
  // largest term setting 2^96): their low bits must survive the conversion
  // to 128 bits, or the sum would be 0 instead of 2^18.
  const std::vector<double> wide = {0x1p70 + 0x1p18, -0x1p70};
  EXPECT_EQ(reproducible_sums({wide}, MPI_COMM_SELF)[0], 0x1p18);
  const std::vector<double> wide_negative = {-0x1p70 - 0x1p18, 0x1p70};
  EXPECT_EQ(reproducible_sums({wide_negative}, MPI_COMM_SELF)[0], -0x1p18);
}

TEST(ReproducibleSum, NonFiniteTermGivesNaNOnEveryRank) {
  std::vector<double> mine(10, 1.0);
  if (world_rank() == world_size() - 1) mine[3] = std::numeric_limits<double>::infinity();
  const auto s = reproducible_sums({mine, std::vector<double>(10, 2.0)}, MPI_COMM_WORLD);
  EXPECT_TRUE(std::isnan(s[0]));
  EXPECT_EQ(s[1], 20.0 * world_size());
}

TEST(HilbertIndex, VisitsEveryCellOnceAndStepsToANeighbour) {
  // 4 x 4 x 4 cell centres: the indices are a permutation of 0..63 and
  // consecutive indices are face neighbours (the defining Hilbert property).
  const int bits = 2, side = 1 << bits;
  std::vector<std::array<int, 3>> at(side * side * side, {-1, -1, -1});
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j)
      for (int k = 0; k < side; ++k) {
        const Vec3 p(-1 + 2.0 * i / (side - 1), -1 + 2.0 * j / (side - 1), -1 + 2.0 * k / (side - 1));
        const std::uint64_t h = hilbert_index(p, bits);
        ASSERT_LT(h, at.size());
        ASSERT_EQ(at[h][0], -1) << "index " << h << " visited twice";
        at[h] = {i, j, k};
      }
  for (std::size_t h = 1; h < at.size(); ++h) {
    int distance = 0;
    for (int c = 0; c < 3; ++c) distance += std::abs(at[h][c] - at[h - 1][c]);
    EXPECT_EQ(distance, 1) << "between indices " << h - 1 << " and " << h;
  }
}

TEST(DomainDecomposition, BalancesParticleCountsWithinOneCell) {
  const auto points = quasi_uniform_points(10242, PointSetKind::automatic);
  for (int ranks : {1, 2, 3, 4, 7}) {
    DomainDecomposition d(0.08, ranks);
    std::vector<std::int64_t> count(d.cells().cell_count(), 0);
    for (const Vec3& p : points) ++count[d.cells().cell_of(p)];
    d.balance(count);
    std::vector<std::int64_t> per_rank(ranks, 0);
    for (std::size_t c = 0; c < count.size(); ++c) per_rank[d.owner_of_cell(c)] += count[c];
    const std::int64_t largest_cell = *std::max_element(count.begin(), count.end());
    const double share = static_cast<double>(points.size()) / ranks;
    // The cut falls at cell boundaries: each share is off by at most one
    // cell's count at either end.
    for (int r = 0; r < ranks; ++r) EXPECT_LE(std::abs(per_rank[r] - share), largest_cell) << ranks << " ranks";
  }
}

TEST(ParticleExchange, GhostsHoldEveryParticleWithinTheSearchRadius) {
  // The whole set on every rank (as at start), kept for the brute force.
  const auto points = quasi_uniform_points(2562, PointSetKind::automatic);
  const double radius = 1.0, rho = 0.12;
  Particles all;
  all.resize(points.size());
  all.owned = points.size();
  for (std::size_t i = 0; i < points.size(); ++i) {
    all.id[i] = static_cast<std::int64_t>(i);
    all.set_position(i, points[i]);
    all.set_velocity(i, Vec3::Zero());
  }
  std::vector<double> tag(3 * points.size());
  for (std::size_t i = 0; i < tag.size(); ++i) tag[i] = static_cast<double>(i); // a width-3 field
  Particles p = all;
  ParticleExchange x(MPI_COMM_WORLD);
  DomainDecomposition d(rho, x.ranks());
  x.select_owned(p, {{&tag, 3}}, d, radius);
  x.build_ghosts(p, {{&tag, 3}}, d, rho, radius);
  std::size_t owned = p.owned, total = owned;
  MPI_Allreduce(MPI_IN_PLACE, &total, 1, MPI_UNSIGNED_LONG, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_EQ(total, points.size()) << "every particle owned exactly once";
  std::set<std::int64_t> here(p.id.begin(), p.id.end());
  EXPECT_EQ(here.size(), p.size()) << "no particle twice on a rank";
  for (std::size_t k = 0; k < p.size(); ++k)
    for (int c = 0; c < 3; ++c) ASSERT_EQ(tag[3 * k + c], 3.0 * p.id[k] + c) << "fields travel with their particle";
  // Brute force: every particle within rho of an owned one is here.
  std::size_t missing = 0;
  for (std::size_t i = 0; i < owned; ++i)
    for (std::size_t j = 0; j < all.size(); ++j) {
      const Vec3 a = p.position(i), b = all.position(j);
      if (std::atan2(a.cross(b).norm(), a.dot(b)) <= rho && !here.count(all.id[j])) ++missing;
    }
  EXPECT_EQ(missing, 0u);
  // Refresh: new values of a field reach the ghosts.
  for (std::size_t k = 0; k < owned; ++k) p.h[k] = 10.0 * p.id[k];
  x.update_ghosts({{&p.h, 1}});
  for (std::size_t k = owned; k < p.size(); ++k) ASSERT_EQ(p.h[k], 10.0 * p.id[k]);
}

TEST(ReferenceSet, ParallelVolumeFitIsBitwiseTheSerialOne) {
  // The set-up's volume fit (distributed conjugate gradients, ghosts
  // refreshed every iteration, reproducible dot products) against the same
  // fit of the whole set on this rank alone; and the point-set figures.
  const auto points = quasi_uniform_points(2562, PointSetKind::automatic);
  const double radius = 6.371e6, skin = 0.3;
  const double spacing = radius * std::sqrt(4 * std::numbers::pi / static_cast<double>(points.size()));
  const SphericalKernel kernel(KernelShape::wendland_c2, 2 * spacing, radius);
  const ReferenceSet serial = make_reference_set(points, kernel, radius, skin);
  const DomainDecomposition d(kernel.support() * (1 + skin) / radius, world_size());
  const ReferenceSet parallel = make_reference_set(points, kernel, radius, skin, d, MPI_COMM_WORLD);
  ASSERT_EQ(parallel.volume.size(), points.size());
  for (std::size_t k = 0; k < points.size(); ++k) ASSERT_TRUE(same_bits(parallel.volume[k], serial.volume[k])) << k;
  EXPECT_EQ(parallel.volume_fit.iterations, serial.volume_fit.iterations);
  EXPECT_TRUE(same_bits(parallel.volume_fit.max_relative_error, serial.volume_fit.max_relative_error));
  // The fit did its job: sum_j V_j W_ij = 1 to the solver's tolerance (1e-14
  // relative residual; 1e-12 for the conditioning of A, as the serial test).
  EXPECT_LT(serial.volume_fit.max_relative_error, 1e-12);
  const PointSetQuality a = point_set_quality(points), b = point_set_quality(points, MPI_COMM_WORLD);
  EXPECT_TRUE(same_bits(a.min_nearest, b.min_nearest));
  EXPECT_TRUE(same_bits(a.mean_nearest, b.mean_nearest));
  EXPECT_TRUE(same_bits(a.max_nearest, b.max_nearest));
}

namespace {

struct RunResult {
  ParticleSnapshot state;
  std::vector<DiagnosticRecord> diagnostics;
};

// Steps of a fixed dt; the list rebuilds (and so migrations and
// re-balancing, every rebuild here) happen as the particles move.
RunResult run_steps(const Case& c, MPI_Comm comm, int steps, const ParticleSnapshot* from = nullptr,
                    double skin = SchemeOptions{}.skin) {
  SimulationSettings s;
  s.particles = 2562;
  s.scheme.skin = skin;
  s.communicator = comm;
  s.rebalance_every = 1;
  Simulation sim(c, s);
  if (from) sim.initialise(*from);
  else sim.initialise();
  RunResult r;
  for (int k = 0; k < steps; ++k) {
    sim.step(900.0, true);
    r.diagnostics.push_back(sim.diagnostics());
  }
  r.state = sim.snapshot(0); // on rank 0; broadcast() hands it to all for a restart
  return r;
}

void expect_same_state(const ParticleSnapshot& a, const ParticleSnapshot& b) {
  ASSERT_EQ(a.id, b.id);
  expect_same_bits(a.x, b.x, "x");
  expect_same_bits(a.y, b.y, "y");
  expect_same_bits(a.z, b.z, "z");
  expect_same_bits(a.u, b.u, "u");
  expect_same_bits(a.v, b.v, "v");
  expect_same_bits(a.w, b.w, "w");
  expect_same_bits(a.h, b.h, "h");
  expect_same_bits(a.m, b.m, "m");
  expect_same_bits(a.zeta, b.zeta, "zeta");
  expect_same_bits(a.ax, b.ax, "ax");
  expect_same_bits(a.velocity_gradient, b.velocity_gradient, "velocity gradient");
}

void expect_same_diagnostics(const std::vector<DiagnosticRecord>& a, const std::vector<DiagnosticRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_TRUE(same_bits(a[k].mass, b[k].mass)) << "mass at step " << k;
    EXPECT_TRUE(same_bits(a[k].energy, b[k].energy)) << "energy at step " << k;
    EXPECT_TRUE(same_bits(a[k].enstrophy, b[k].enstrophy)) << "enstrophy at step " << k;
    for (int c = 0; c < 3; ++c)
      EXPECT_TRUE(same_bits(a[k].angular_momentum[c], b[k].angular_momentum[c])) << "angular momentum " << k;
    EXPECT_TRUE(same_bits(a[k].h_min, b[k].h_min) && same_bits(a[k].h_max, b[k].h_max)) << "h bounds " << k;
  }
}

// Broadcasts a snapshot held on rank 0 to every rank.
void broadcast(ParticleSnapshot& s) {
  long n = static_cast<long>(s.size());
  MPI_Bcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  MPI_Bcast(&s.time, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  MPI_Bcast(&s.steps, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  MPI_Bcast(&s.last_cfl, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  s.id.resize(n);
  MPI_Bcast(s.id.data(), static_cast<int>(n), MPI_INT64_T, 0, MPI_COMM_WORLD);
  for (auto* a : {&s.x, &s.y, &s.z, &s.u, &s.v, &s.w, &s.m, &s.h, &s.ax, &s.ay, &s.az, &s.zeta, &s.balsara,
                  &s.velocity_gradient, &s.volume}) {
    long size = static_cast<long>(a->size());
    MPI_Bcast(&size, 1, MPI_LONG, 0, MPI_COMM_WORLD);
    a->resize(size);
    MPI_Bcast(a->data(), static_cast<int>(size), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  }
}

} // namespace

TEST(ParallelRun, W6IsBitwiseTheSerialRun) {
  const auto c = make_case("W6", {});
  const RunResult serial = run_steps(*c, MPI_COMM_SELF, 30);
  const RunResult parallel = run_steps(*c, MPI_COMM_WORLD, 30);
  expect_same_diagnostics(serial.diagnostics, parallel.diagnostics);
  if (world_rank() == 0) expect_same_state(serial.state, parallel.state);
}

TEST(ParallelRun, W5WithTopographyIsBitwiseTheSerialRun) {
  const auto c = make_case("W5", {});
  const RunResult serial = run_steps(*c, MPI_COMM_SELF, 20);
  const RunResult parallel = run_steps(*c, MPI_COMM_WORLD, 20);
  expect_same_diagnostics(serial.diagnostics, parallel.diagnostics);
  if (world_rank() == 0) expect_same_state(serial.state, parallel.state);
}

TEST(ParallelRun, ResultsDoNotDependOnTheVerletSkin) {
  // The argument behind rank-count independence: the pairs inside the
  // support, in id order, are the same whenever the list was built, so lists
  // of other skins (rebuilt at other steps, on other ranks) give the same bits.
  const auto c = make_case("W6", {});
  const RunResult thin = run_steps(*c, MPI_COMM_WORLD, 20, nullptr, 0.1);
  const RunResult thick = run_steps(*c, MPI_COMM_WORLD, 20, nullptr, 0.5);
  expect_same_diagnostics(thin.diagnostics, thick.diagnostics);
  if (world_rank() == 0) expect_same_state(thin.state, thick.state);
}

TEST(ParallelRun, RestartedRunIsBitwiseTheUnsplitRun) {
  const auto c = make_case("W6", {});
  const RunResult unsplit = run_steps(*c, MPI_COMM_WORLD, 24);
  RunResult first = run_steps(*c, MPI_COMM_WORLD, 12);
  broadcast(first.state);
  const RunResult second = run_steps(*c, MPI_COMM_WORLD, 12, &first.state);
  if (world_rank() == 0) {
    EXPECT_EQ(second.state.steps, 24);
    expect_same_state(unsplit.state, second.state);
  }
  const std::vector<DiagnosticRecord> tail(unsplit.diagnostics.begin() + 12, unsplit.diagnostics.end());
  expect_same_diagnostics(tail, second.diagnostics);
}
