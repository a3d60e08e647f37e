// find_instability() names the failing particle whichever lane of the
// vector pre-check it falls in (the first, one inside a batch of eight, the
// tail past the last whole batch), for each rule; and fastest_signal_speed()
// gives the bits of the one-by-one maximum it replaced.
#include "cases/registry.hpp"
#include "solver/sph/signal_speed.hpp"
#include "solver/simulation/stability_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

using namespace sphsw;

namespace {

// W2 at 642 particles: 80 whole batches of eight and a tail of two.
struct W2Run {
  std::unique_ptr<Case> c = make_case("W2", {});
  Simulation sim{*c, settings()};
  W2Run() { sim.initialise(); }
  static SimulationSettings settings() {
    SimulationSettings s;
    s.particles = 642;
    return s;
  }
};

std::vector<std::size_t> probed_particles(std::size_t owned) { return {0, 13, owned / 2 + 5, owned - 1}; }

} // namespace

TEST(StabilityCheck, SoundStateHasNoInstability) {
  W2Run run;
  ASSERT_EQ(run.sim.particles().owned % 8, 2u); // the tail is exercised
  EXPECT_FALSE(find_instability(run.sim).has_value());
}

TEST(StabilityCheck, NamesTheNonFiniteParticleInEveryLane) {
  W2Run run;
  Particles& p = run.sim.particles();
  std::vector<double>* fields[] = {&p.x, &p.y, &p.z, &p.u, &p.v, &p.w, &p.h, &p.m};
  const char* names[] = {"position x", "position y", "position z", "velocity u",
                         "velocity v", "velocity w", "depth h",    "mass m"};
  for (std::size_t i : probed_particles(p.owned)) {
    for (int k = 0; k < 8; ++k) {
      for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        const double kept = (*fields[k])[i];
        (*fields[k])[i] = bad;
        const auto x = find_instability(run.sim);
        (*fields[k])[i] = kept;
        ASSERT_TRUE(x.has_value()) << "particle " << i << " " << names[k];
        EXPECT_EQ(x->particle, static_cast<long long>(p.id[i]));
        EXPECT_EQ(x->quantity, names[k]);
        EXPECT_EQ(x->rule, "must be finite");
      }
    }
  }
  EXPECT_FALSE(find_instability(run.sim).has_value());
}

TEST(StabilityCheck, NamesTheDryParticleInEveryLane) {
  W2Run run;
  Particles& p = run.sim.particles();
  for (std::size_t i : probed_particles(p.owned)) {
    for (double bad : {0.0, -1.0}) {
      const double kept = p.h[i];
      p.h[i] = bad;
      const auto x = find_instability(run.sim);
      p.h[i] = kept;
      ASSERT_TRUE(x.has_value()) << "particle " << i;
      EXPECT_EQ(x->particle, static_cast<long long>(p.id[i]));
      EXPECT_EQ(x->quantity, "depth h");
      EXPECT_EQ(x->rule, "must be > 0");
    }
    // A subnormal depth is positive: the vector test defers it to the
    // one-by-one search, which passes it.
    const double kept = p.h[i];
    p.h[i] = std::numeric_limits<double>::denorm_min();
    EXPECT_FALSE(find_instability(run.sim).has_value()) << "particle " << i;
    p.h[i] = kept;
  }
}

// The rule's bound is 1e-9 of the radius: 2e-9 off fails, 0.5e-9 passes, in
// and out.
TEST(StabilityCheck, NamesTheParticleOffTheSphereInEveryLane) {
  W2Run run;
  Particles& p = run.sim.particles();
  for (std::size_t i : probed_particles(p.owned)) {
    for (double scale : {1 + 2e-9, 1 - 2e-9, 1 + 0.5e-9, 1 - 0.5e-9}) {
      const double kx = p.x[i], ky = p.y[i], kz = p.z[i];
      p.x[i] *= scale, p.y[i] *= scale, p.z[i] *= scale;
      const auto x = find_instability(run.sim);
      p.x[i] = kx, p.y[i] = ky, p.z[i] = kz;
      if (std::abs(scale - 1) < 1e-9) {
        EXPECT_FALSE(x.has_value()) << "particle " << i << " scale - 1 = " << scale - 1;
        continue;
      }
      ASSERT_TRUE(x.has_value()) << "particle " << i << " scale - 1 = " << scale - 1;
      EXPECT_EQ(x->particle, static_cast<long long>(p.id[i]));
      EXPECT_EQ(x->quantity, "|X| - a [m]");
    }
  }
}

// The lanes' maximum against a loop over the particles one at a time, with
// the velocity's norm from Eigen as Simulation had it: equal to the bit,
// for counts with and without a tail, with a NaN depth or velocity among
// them (passed over, as std::max does) and with negative depths.
TEST(SignalSpeed, LanesGiveTheOneByOneMaximumToTheBit) {
  std::mt19937_64 random(12);
  std::uniform_real_distribution<double> uniform(-1, 1);
  for (std::size_t n : {0u, 1u, 7u, 8u, 9u, 642u, 1001u}) {
    for (int nan_at : {-1, 0, 5, 100}) {
      for (double wave : {9.80616, 0.0}) {
        Particles p;
        p.resize(n);
        p.owned = n;
        for (std::size_t i = 0; i < n; ++i) {
          p.h[i] = 8000 * (1 + 0.9 * uniform(random)) - (i % 97 == 3 ? 9000 : 0);
          p.u[i] = 40 * uniform(random), p.v[i] = 40 * uniform(random), p.w[i] = 40 * uniform(random);
        }
        if (nan_at >= 0 && static_cast<std::size_t>(nan_at) < n)
          (nan_at % 2 ? p.u : p.h)[static_cast<std::size_t>(nan_at)] = std::numeric_limits<double>::quiet_NaN();
        double one_by_one = 0;
        for (std::size_t i = 0; i < n; ++i)
          one_by_one = std::max(one_by_one, std::sqrt(wave * std::max(p.h[i], 0.0)) + p.velocity(i).norm());
        const double lanes = fastest_signal_speed(p, wave);
        EXPECT_EQ(std::memcmp(&lanes, &one_by_one, sizeof(double)), 0)
            << "n " << n << " nan at " << nan_at << " wave " << wave << ": " << lanes << " against " << one_by_one;
      }
    }
  }
}
