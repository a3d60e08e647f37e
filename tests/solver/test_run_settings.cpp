// The option table (solver/run/run_settings.hpp): names and ranges checked in
// one place, the attributes a run file records, and a restart's agreement
// with the file it continues.
#include "solver/run/run_settings.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace sphsw;

TEST(RunSettings, NamesAndRangesAreChecked) {
  RunSettings s;
  const auto& kernel = *find_setting_option("kernel");
  kernel.set(s, std::string("wendland-c4"));
  EXPECT_EQ(s.simulation.scheme.kernel, KernelShape::wendland_c4);
  EXPECT_THROW(kernel.set(s, std::string("gauss")), std::invalid_argument);
  EXPECT_THROW(kernel.set(s, 1.0), std::invalid_argument);
  const auto& eta = *find_setting_option("eta");
  EXPECT_THROW(eta.set(s, 0.5), std::invalid_argument);
  EXPECT_THROW(eta.parse("1.5x"), std::invalid_argument);
  eta.set(s, eta.parse("2"));
  EXPECT_EQ(s.simulation.scheme.eta, 2.0);
  EXPECT_THROW(find_setting_option("particles")->set(s, 1000.5), std::invalid_argument);
  EXPECT_THROW(find_setting_option("cfl")->set(s, 0.0), std::invalid_argument);
  try {
    find_setting_option("particles")->set(s, 100.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    // The range has an upper bound since issue 13 (1e9, run_settings.cpp).
    EXPECT_STREQ(e.what(), "--particles must lie in [642, 1e+09], got 100");
  }
  // Issue 13, defect 6: every number option rejects NaN, infinities and
  // values outside its range, the contact repulsion's included.
  for (const auto& o : setting_options()) {
    if (o.is_name) continue;
    for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL, -5.0, 1e300})
      EXPECT_THROW(o.set(s, bad), std::invalid_argument) << "--" << o.name << " " << bad;
  }
  EXPECT_THROW(find_setting_option("contact-radius")->parse("nan x"), std::invalid_argument);
  EXPECT_THROW(parse_number("days", "1e400"), std::invalid_argument);
  EXPECT_THROW(parse_number("days", "0", run_ranges::days), std::invalid_argument);
  EXPECT_EQ(parse_number("days", "2.5", run_ranges::days), 2.5);
  SimulationSettings bad;
  bad.scheme.skin = 2;
  EXPECT_THROW(check_settings(bad), std::invalid_argument);
  EXPECT_NO_THROW(check_settings(SimulationSettings{}));
}

TEST(RunSettings, AttributesRecordEveryRecordedOptionAndRestoreIt) {
  RunSettings s;
  s.simulation.particles = 2562;
  s.simulation.scheme.viscosity_switch = ViscositySwitch::balsara;
  s.simulation.cfl = 0.3;
  s.diagnostics_every = 7;
  format::Attributes a;
  add_settings_attributes(s, a);
  EXPECT_EQ(a.numbers.at("particles"), 2562.0);
  EXPECT_EQ(a.text.at("viscosity_switch"), "balsara");
  EXPECT_EQ(a.text.at("pressure_gradient"), "least-squares");
  EXPECT_EQ(a.text.at("depth_equation"), "continuity");
  EXPECT_EQ(a.numbers.at("remap_every"), 10.0);
  EXPECT_EQ(a.numbers.at("remap_degree"), 2.0);
  EXPECT_EQ(a.text.at("remap_interpolation"), "twicing");
  EXPECT_EQ(a.text.at("output_reconstruction"), "twicing");
  EXPECT_EQ(a.text.at("particle_set"), "fibonacci");
  EXPECT_EQ(a.numbers.at("viscosity_alpha"), 0.0);
  EXPECT_EQ(a.numbers.at("diagnostics_every"), 7.0);
  EXPECT_FALSE(a.numbers.count("rebalance_every")); // not recorded: the results do not depend on it
  RunSettings restored;
  restore_settings(restored, a, "run.nc", {{"cfl", 0.3}});
  EXPECT_EQ(restored.simulation.particles, 2562u);
  EXPECT_EQ(restored.simulation.scheme.viscosity_switch, ViscositySwitch::balsara);
  EXPECT_EQ(restored.diagnostics_every, 7);
  EXPECT_THROW(restore_settings(restored, a, "run.nc", {{"cfl", 0.4}}), std::invalid_argument);
  // A file from before --diffusion existed (no attribute) ran inviscid: its
  // restart takes the default, 0; a file that records it keeps its value.
  a.numbers["diffusion"] = 1e5;
  restore_settings(restored, a, "run.nc", {});
  EXPECT_EQ(restored.simulation.scheme.diffusion, 1e5);
  a.numbers.erase("diffusion");
  restore_settings(restored, a, "run.nc", {});
  EXPECT_EQ(restored.simulation.scheme.diffusion, 0.0);
  a.numbers.erase("skin");
  EXPECT_THROW(restore_settings(restored, a, "run.nc", {}), std::runtime_error);
}
