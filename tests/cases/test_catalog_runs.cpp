// The solver runs every available case and variant of the catalog at the
// ladder's smallest N, with the catalog's solver settings (applied as sphsw
// run applies them): a short run (0.05 days, a few steps) that must stay
// finite, on the sphere, and keep its mass.
#include "cases/catalog.hpp"
#include "cases/registry.hpp"
#include "solver/run/run_settings.hpp"
#include "solver/simulation/simulation.hpp"
#include "solver/sph/diffusion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace sphsw;

TEST(CatalogRuns, EveryAvailableVariantRunsAtTheSmallestN) {
  for (const auto& c : load_catalog()) {
    if (!c.available()) continue;
    for (const auto& v : c.variants) {
      SCOPED_TRACE(c.id + " " + v.name);
      const auto k = make_case(c.id, v.options);
      RunSettings s;
      apply_catalog_settings(s, c, {}, &v);
      s.simulation.particles = c.ladder.front();
      Simulation sim(*k, s.simulation);
      sim.initialise();
      double mass0 = 0;
      for (std::size_t i = 0; i < sim.particles().owned; ++i) mass0 += sim.particles().m[i];
      const double t_end = 0.05 * earth::day;
      int steps = 0;
      while (sim.time() < t_end && steps < 1000) {
        const double remaining = t_end - sim.time();
        const double n = std::ceil(remaining / sim.stable_time_step());
        sim.step(n <= 1 ? remaining : remaining / n, n <= 1);
        if (n <= 1) sim.set_time(t_end);
        ++steps;
      }
      EXPECT_EQ(sim.time(), t_end);
      const Particles& p = sim.particles();
      double mass = 0, worst_radius = 0;
      bool finite = true;
      for (std::size_t i = 0; i < p.owned; ++i) {
        mass += p.m[i];
        finite = finite && std::isfinite(p.h[i]) && p.velocity(i).allFinite();
        worst_radius = std::max(worst_radius, std::abs(p.position(i).norm() / earth::radius - 1));
      }
      EXPECT_TRUE(finite);
      // |X| = a is kept to round-off by every integrator (geodesic drift,
      // projected RK4 stages).
      EXPECT_LT(worst_radius, 1e-13);
      if (s.simulation.scheme.diffusion > 0) {
        // The depth's diffusion moves fluid between particles: the total
        // changes by the particle quadrature of int nu lap_s(h + hs) dA = 0,
        // the least-squares Laplacian not being conservative
        // (docs/design/method.md, "Diffusion"). Bounded against the gross
        // change t sum_i V_i nu |lap_s(h + hs)_i|, estimated from the final
        // state's h by the final weights (the flow hardly changes in 0.05 days).
        // GAL perturbed at N = 2562: measured 1.9e-4 of it (the gross change
        // 4.1e-6 of the mass), so 1e-2 leaves a 50x margin; a diffusion of
        // h itself through a non-conservative sum of O(1) would exceed it.
        ASSERT_FALSE(c.terms.forcing); // a forced case would need both bounds
        std::vector<double> surface(p.h), lap;
        // Owned particles only here (one rank), so f_j of every pair is there.
        ASSERT_EQ(p.size(), p.owned);
        for (std::size_t i = 0; i < p.size(); ++i) surface[i] += k->topography(p.position(i));
        surface_laplacian(p, sim.pair_geometry(), surface, lap);
        double gross = 0;
        for (std::size_t i = 0; i < p.owned; ++i)
          gross += p.m[i] / p.h[i] * s.simulation.scheme.diffusion * std::abs(lap[i]) * t_end;
        EXPECT_GT(gross, 1e-12 * mass0) << "the depth diffuses";
        std::printf("  %s %s: net mass change %.2e of the gross diffusion %.2e (relative to the mass)\n",
                    c.id.c_str(), v.name.c_str(), std::abs(mass - mass0) / gross, gross / mass0);
        EXPECT_LT(std::abs(mass - mass0), 1e-2 * gross);
      } else if (!c.terms.forcing) {
        // Constant masses: the total changes only by summation round-off.
        EXPECT_NEAR(mass, mass0, 1e-13 * std::abs(mass0));
      } else {
        // A depth source changes the masses. W4's exact total is constant
        // (its depth pattern only translates and div(h U) integrates to
        // zero: int S dA = 0), so the net change is the particle
        // quadrature's error of int S dA, far below the gross change
        // t sum_i V_i |S_i| (1.4e-5 of the mass here); measured 3.6e-5 of
        // it at N = 2562, so 1e-3 leaves a 27x margin; a source with a
        // non-zero global mean would exceed it. (S itself is checked by the
        // residual test, its time integration by tests/solver/test_forcing.cpp.)
        double gross = 0;
        for (std::size_t i = 0; i < p.owned; ++i)
          gross += p.m[i] / p.h[i] * std::abs(k->depth_forcing(t_end, p.position(i))) * t_end;
        EXPECT_GT(gross, 1e-6 * mass0) << "the forced case has a depth source";
        EXPECT_LT(std::abs(mass - mass0), 1e-3 * gross);
        std::printf("  %s: net mass change %.2e of the gross source %.2e (relative to the mass)\n", c.id.c_str(),
                    std::abs(mass - mass0) / gross, gross / mass0);
      }
    }
  }
}

// The catalog's [solver] tables name options of the option table; an
// option there that the table does not know, or that the catalog may not
// set, is an error naming the file.
TEST(CatalogRuns, SolverTablesNameRunOptions) {
  for (const auto& c : load_catalog()) {
    RunSettings s;
    EXPECT_NO_THROW(apply_catalog_settings(s, c)) << c.id;
  }
  CatalogEntry w1 = catalog_entry("W1");
  RunSettings s;
  EXPECT_EQ(apply_catalog_settings(s, w1), "eta = 1.000000");
  EXPECT_EQ(s.simulation.scheme.eta, 1.0);
  RunSettings kept;
  EXPECT_EQ(apply_catalog_settings(kept, w1, {"eta"}), "");
  EXPECT_EQ(kept.simulation.scheme.eta, SchemeOptions{}.eta);
  w1.solver_options["frobnicate"] = 1.0;
  EXPECT_THROW(apply_catalog_settings(s, w1), std::runtime_error);
  w1.solver_options = {{"particles", 642.0}};
  EXPECT_THROW(apply_catalog_settings(s, w1), std::runtime_error);
  w1.solver_options = {{"eta", 0.1}};
  EXPECT_THROW(apply_catalog_settings(s, w1), std::runtime_error);
}

// A variant's `solver = {...}` comes after the case's [solver] (a key in
// both: the variant's) and before the command line (the options in 'keep'
// are left as given); without the variant only the case's apply. Its keys
// are checked as the case's.
TEST(CatalogRuns, VariantSolverSettingsComeAfterTheCasesAndBeforeTheCommandLine) {
  const CatalogEntry gal = catalog_entry("GAL");
  const CatalogVariant* perturbed = nullptr;
  const CatalogVariant* unperturbed = nullptr;
  for (const auto& v : gal.variants) (v.name == "perturbed" ? perturbed : unperturbed) = &v;
  ASSERT_TRUE(perturbed && unperturbed);
  RunSettings s;
  EXPECT_EQ(apply_catalog_settings(s, gal, {}, perturbed), "diffusion = 100000.000000");
  EXPECT_EQ(s.simulation.scheme.diffusion, 1.0e5);
  RunSettings plain;
  EXPECT_EQ(apply_catalog_settings(plain, gal, {}, unperturbed), "");
  EXPECT_EQ(apply_catalog_settings(plain, gal), "");
  EXPECT_EQ(plain.simulation.scheme.diffusion, 0.0);
  RunSettings kept;
  kept.simulation.scheme.diffusion = 3.0; // as the command line set it
  EXPECT_EQ(apply_catalog_settings(kept, gal, {"diffusion"}, perturbed), "");
  EXPECT_EQ(kept.simulation.scheme.diffusion, 3.0);

  CatalogEntry both = gal;
  both.solver_options = {{"diffusion", 2.0e5}, {"eta", 1.25}};
  RunSettings layered;
  EXPECT_EQ(apply_catalog_settings(layered, both, {}, perturbed), "eta = 1.250000, diffusion = 100000.000000");
  EXPECT_EQ(layered.simulation.scheme.diffusion, 1.0e5); // the variant's
  EXPECT_EQ(layered.simulation.scheme.eta, 1.25);        // the case's
  RunSettings case_only;
  apply_catalog_settings(case_only, both, {}, unperturbed);
  EXPECT_EQ(case_only.simulation.scheme.diffusion, 2.0e5);

  CatalogVariant bad = *perturbed;
  bad.solver_options = {{"frobnicate", 1.0}};
  EXPECT_THROW(apply_catalog_settings(s, gal, {}, &bad), std::runtime_error);
  bad.solver_options = {{"diffusion", -1.0}};
  try {
    apply_catalog_settings(s, gal, {}, &bad);
    FAIL() << "a negative diffusion was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("variant 'perturbed' solver --diffusion must lie in [0, 1e+07]"),
              std::string::npos)
        << e.what();
  }
}
