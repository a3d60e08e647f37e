// The declarative catalog (cases/*.toml) and the C++ registry must agree:
// the same ids, titles, sources, physics terms, parameters, run lengths,
// output days and availability, for every variant.
#include "cases/catalog.hpp"
#include "cases/registry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

using namespace sphsw;

namespace {

const std::vector<CatalogEntry>& catalog() {
  static const auto c = load_catalog();
  return c;
}

} // namespace

TEST(Catalog, ListsW1ToW7GalAndLsbInOrder) {
  std::vector<std::string> ids;
  for (const auto& c : catalog()) ids.push_back(c.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"W1", "W2", "W3", "W4", "W5", "W6", "W7", "GAL", "LSB"}));
}

TEST(Catalog, SameIdsAsTheRegistry) {
  std::set<std::string> toml, cpp;
  for (const auto& c : catalog()) toml.insert(c.id);
  for (const auto& e : case_catalog()) cpp.insert(e.id);
  EXPECT_EQ(toml, cpp);
}

TEST(Catalog, UnavailableCasesGiveTheRegistrysReason) {
  for (const auto& c : catalog()) {
    SCOPED_TRACE(c.id);
    for (const auto& e : case_catalog()) {
      if (e.id != c.id) continue;
      EXPECT_EQ(c.available(), static_cast<bool>(e.make));
      if (!c.available()) {
        EXPECT_FALSE(c.unavailable_reason.empty());
        EXPECT_EQ(c.unavailable_reason, e.availability);
        EXPECT_TRUE(c.variants.empty());
      }
      EXPECT_EQ(c.title, e.title);
    }
  }
  const auto w7 = std::find_if(catalog().begin(), catalog().end(), [](const auto& c) { return c.id == "W7"; });
  ASSERT_NE(w7, catalog().end());
  EXPECT_EQ(w7->reference, ReferenceKind::unavailable);
}

TEST(Catalog, EveryVariantMatchesTheCppCase) {
  for (const auto& c : catalog()) {
    for (const auto& v : c.variants) {
      SCOPED_TRACE(c.id + " " + v.name);
      const auto k = make_case(c.id, v.options);
      EXPECT_EQ(k->id(), c.id);
      EXPECT_EQ(k->title(), c.title);
      EXPECT_EQ(k->source(), c.source);
      EXPECT_EQ(k->terms().momentum, c.terms.momentum);
      EXPECT_EQ(k->terms().coriolis, c.terms.coriolis);
      EXPECT_EQ(k->terms().topography, c.terms.topography);
      EXPECT_EQ(k->default_days(), v.days);
      EXPECT_EQ(k->default_output_days(), v.output_days);
      EXPECT_EQ(k->has_exact_solution(), v.reference == ReferenceKind::analytic);
      const auto p = k->parameters();
      // Parameters are written to 17 significant digits in the TOML files
      // (or are exact decimals), so they agree to a few ulps.
      for (const auto& [name, value] : c.parameters) {
        ASSERT_TRUE(p.count(name)) << "C++ case lacks parameter " << name;
        EXPECT_NEAR(p.at(name), value, 1e-14 * std::max(1.0, std::abs(value))) << name;
      }
      if (v.options.alpha) {
        EXPECT_NEAR(p.at("alpha"), *v.options.alpha, 1e-15);
      }
      if (v.options.perturbed) {
        EXPECT_EQ(p.at("perturbed"), *v.options.perturbed ? 1.0 : 0.0);
      }
    }
  }
}

TEST(Catalog, LaddersAndThresholdsAreUsable) {
  for (const auto& c : catalog()) {
    SCOPED_TRACE(c.id);
    ASSERT_FALSE(c.ladder.empty());
    EXPECT_GE(c.ladder.front(), 642u);
    if (c.available()) {
      EXPECT_FALSE(c.thresholds.limits.empty()) << "an available case needs pass/fail thresholds";
      EXPECT_GT(c.thresholds.particles, 0u);
    }
    for (const auto& [k, v] : c.thresholds.limits) EXPECT_GT(v, 0.0) << k;
  }
}

TEST(Catalog, BadFilesFailWithTheFileAndTheKey) {
  const auto dir = std::filesystem::temp_directory_path() / "sphsw_catalog_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "bad.toml").string();
  std::ofstream(path) << "id = \"X\"\ntitle = \"t\"\nsource = \"s\"\n[physics]\nmomentum = true\ncoriolis = true\n"
                         "topography = false\n[run]\ndays = 1\noutput_days = [1]\n[reference]\nkind = \"guess\"\n";
  try {
    load_catalog_file(path);
    FAIL() << "no error for an unknown reference kind";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("guess"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}
