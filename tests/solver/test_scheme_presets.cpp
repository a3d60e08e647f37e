// The scheme presets (solver/run/scheme_presets.hpp): each a valid set of
// the option table's values, the summation preset the summation scheme the
// tests of its own properties use, and a run's settings resolved in the
// order defaults < preset < catalog [solver] < command line, with the
// departures from the preset recorded.
#include "solver/run/run_request.hpp"
#include "solver/run/scheme_presets.hpp"

#include <gtest/gtest.h>

using namespace sphsw;

TEST(SchemePresets, EveryPresetIsValidAndTheDefaultIsTheDefaults) {
  ASSERT_FALSE(scheme_presets().empty());
  EXPECT_EQ(default_scheme_preset(), "remapped");
  EXPECT_TRUE(scheme_presets().front().settings.empty()); // the options' own defaults
  for (const auto& p : scheme_presets()) {
    RunSettings s;
    EXPECT_NO_THROW(apply_scheme_preset(s, p)) << p.name;
    EXPECT_NO_THROW(check_settings(s.simulation)) << p.name;
    EXPECT_EQ(scheme_departures(s, p), "none") << p.name;
  }
  EXPECT_EQ(find_scheme_preset("papr"), nullptr);
  EXPECT_EQ(scheme_preset_names(), "remapped | paper | summation");
}

TEST(SchemePresets, SummationIsTheSummationScheme) {
  RunSettings s;
  apply_scheme_preset(s, *find_scheme_preset("summation"));
  const SchemeOptions want = summation_sph_scheme();
  const SchemeOptions& got = s.simulation.scheme;
  EXPECT_EQ(got.depth, want.depth);
  EXPECT_EQ(got.gradient, want.gradient);
  EXPECT_EQ(got.remap_every, want.remap_every);
  EXPECT_EQ(got.output, want.output);
  EXPECT_EQ(got.viscosity_alpha, want.viscosity_alpha);
  EXPECT_EQ(got.viscosity_beta, want.viscosity_beta);
  EXPECT_EQ(got.viscosity_switch, want.viscosity_switch);
  EXPECT_EQ(got.eta, want.eta);
  EXPECT_EQ(got.kernel, want.kernel);
}

// The paper's scheme is purely Lagrangian: no remap, and the summation depth
// with the kernel gradient, whose pair forces conserve angular momentum.
TEST(SchemePresets, PaperIsPurelyLagrangian) {
  RunSettings s;
  apply_scheme_preset(s, *find_scheme_preset("paper"));
  EXPECT_EQ(s.simulation.scheme.remap_every, 0);
  EXPECT_EQ(s.simulation.scheme.depth, DepthEquation::summation);
  EXPECT_EQ(s.simulation.scheme.gradient, PressureGradient::symmetric);
  EXPECT_GT(s.simulation.scheme.viscosity_alpha, 0.0);
}

TEST(SchemePresets, ResolveAppliesPresetThenCatalogThenCommandLine) {
  RunRequest r;
  r.case_id = "W1"; // its catalog [solver] table sets eta = 1
  r.out = "unused.nc";
  r.scheme = "paper";
  ResolvedRun run = resolve(r);
  EXPECT_EQ(run.scheme, "paper");
  EXPECT_EQ(run.settings.simulation.scheme.depth, DepthEquation::summation); // the preset's
  EXPECT_EQ(run.settings.simulation.scheme.eta, 1.0);                      // the catalog's over the preset
  EXPECT_EQ(run.scheme_departures, "eta=1");
  r.given["eta"] = "2.5";
  r.given["viscosity"] = "0.5";
  run = resolve(r);
  EXPECT_EQ(run.settings.simulation.scheme.eta, 2.5); // the command line's over both
  EXPECT_EQ(run.settings.simulation.scheme.viscosity_alpha, 0.5);
  EXPECT_EQ(run.scheme_departures, "eta=2.5, viscosity=0.5");
  r.given.clear();
  r.scheme.clear();
  run = resolve(r);
  EXPECT_EQ(run.scheme, "remapped");
  EXPECT_EQ(run.settings.simulation.scheme.remap_every, SchemeOptions{}.remap_every);
  r.scheme = "nonsense";
  EXPECT_THROW(resolve(r), std::invalid_argument);
}
