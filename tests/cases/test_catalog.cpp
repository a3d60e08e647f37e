// The catalog (cases/*.toml) is the one place of each case's data; the C++
// case files hold the fields. What the two halves must agree on: every
// available case has a C++ file and every C++ file a catalog entry; every
// variant can be made, with the catalog's run length, output days and
// parameters; the reference kind says "analytic" exactly where the C++ case
// has an exact solution; the first variant is what a case is made with by
// default.
#include "cases/catalog.hpp"
#include "cases/registry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

TEST(Catalog, AvailableCasesAreTheRegisteredOnes) {
  std::set<std::string> available, registered;
  for (const auto& c : catalog())
    if (c.available()) available.insert(c.id);
  for (const auto& id : registered_cases()) registered.insert(id);
  EXPECT_EQ(available, registered);
}

TEST(Catalog, UnavailableCasesSayWhy) {
  for (const auto& c : catalog()) {
    if (c.available()) continue;
    SCOPED_TRACE(c.id);
    EXPECT_FALSE(c.unavailable_reason.empty());
    EXPECT_TRUE(c.variants.empty());
    try {
      make_case(c.id, {});
      FAIL() << "an unavailable case was made";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.unavailable_reason), std::string::npos) << e.what();
    }
  }
  const auto w7 = std::find_if(catalog().begin(), catalog().end(), [](const auto& c) { return c.id == "W7"; });
  ASSERT_NE(w7, catalog().end());
  EXPECT_EQ(w7->reference, ReferenceKind::unavailable);
}

TEST(Catalog, EveryVariantIsMadeWithTheCatalogsData) {
  for (const auto& c : catalog()) {
    for (const auto& v : c.variants) {
      SCOPED_TRACE(c.id + " " + v.name);
      const auto k = make_case(c.id, v.options);
      EXPECT_EQ(k->id(), c.id);
      EXPECT_EQ(k->title(), c.title);
      EXPECT_EQ(k->default_days(), v.days);
      EXPECT_EQ(k->default_output_days(), v.output_days);
      EXPECT_EQ(k->has_exact_solution(), v.reference == ReferenceKind::analytic);
      EXPECT_EQ(c.variant_of(k->options()), &v) << "the case's options do not name its variant";
      const auto p = k->parameters();
      // the case's parameters, those a variant sets in their place (W2 "u0 doubled")
      for (const auto& [name, value] : c.parameters)
        EXPECT_EQ(p.at(name), v.parameters.count(name) ? v.parameters.at(name) : value) << name;
      if (v.options.alpha) {
        EXPECT_EQ(p.at("alpha"), *v.options.alpha);
      }
      if (v.options.perturbed) {
        EXPECT_EQ(p.at("perturbed"), *v.options.perturbed ? 1.0 : 0.0);
      }
    }
  }
}

TEST(Catalog, TheFirstVariantIsTheDefault) {
  for (const auto& c : catalog()) {
    if (!c.available()) continue;
    SCOPED_TRACE(c.id);
    const auto k = make_case(c.id, {});
    EXPECT_EQ(c.variant_of(k->options()), &c.variants.front());
    EXPECT_EQ(k->parameters(), make_case(c.id, c.variants.front().options)->parameters());
  }
}

TEST(Catalog, VariantSlugsNameFilesUniquely) {
  for (const auto& c : catalog()) {
    std::set<std::string> slugs;
    for (const auto& v : c.variants) EXPECT_TRUE(slugs.insert(v.slug()).second) << c.id << " " << v.slug();
  }
  CatalogVariant v;
  v.options.alpha = 1.5207963267948965;
  EXPECT_EQ(v.slug(), "alpha1.521");
  v.options = {};
  v.options.perturbed = true;
  EXPECT_EQ(v.slug(), "perturbed1");
  v.options = {};
  v.name = "a b/c";
  EXPECT_EQ(v.slug(), "a_b_c");
}

TEST(Catalog, SpectralCasesAreThoseWithMomentum) {
  std::set<std::string> spectral;
  for (const auto& c : catalog()) {
    if (c.spectral.supported) {
      spectral.insert(c.id);
      EXPECT_TRUE(c.terms.momentum) << c.id;
    }
  }
  EXPECT_EQ(spectral, (std::set<std::string>{"W2", "W5", "W6", "GAL", "LSB"}));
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

TEST(Catalog, UnknownIdsNameTheKnownOnes) {
  try {
    make_case("W99", {});
    FAIL() << "no error for an unknown case";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown case 'W99' (known: W1"), std::string::npos) << e.what();
  }
}

TEST(Catalog, BadFilesFailWithTheFileAndTheKey) {
  const auto dir = std::filesystem::temp_directory_path() / "sphsw_catalog_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "bad.toml").string();
  const std::string head = "id = \"X\"\ntitle = \"t\"\nsource = \"s\"\n[physics]\nmomentum = false\ncoriolis = true\n"
                           "topography = false\n[run]\ndays = 1\noutput_days = [1]\n";
  auto expect_failure = [&](const std::string& text, const std::string& key) {
    std::ofstream(path) << head << text;
    try {
      load_catalog_file(path);
      FAIL() << "no error for " << key;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("bad.toml"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expect_failure("[reference]\nkind = \"guess\"\n", "guess");
  expect_failure("[reference]\nkind = \"unavailable\"\nreason = \"r\"\n[resolution]\nladder = [642]\n"
                 "[spectral]\ndissipation = \"none\"\n",
                 "spectral");
  expect_failure("[reference]\nkind = \"unavailable\"\nreason = \"r\"\n[resolution]\nladder = [642]\n"
                 "[solver]\neta = true\n",
                 "eta");
  expect_failure("[reference]\nkind = \"analytic\"\n[resolution]\nladder = [642]\n[[variants]]\nname = \"a\"\n"
                 "judged = 1\n",
                 "judged must be true or false");
  expect_failure("[reference]\nkind = \"analytic\"\n[resolution]\nladder = [642]\n[saturates]\ngrid = \"why\"\n",
                 "[saturates] keys are sph and spectral");
  expect_failure("[reference]\nkind = \"analytic\"\n[resolution]\nladder = [642]\n[saturates]\nsph = 1\n",
                 "must say why");
  expect_failure("[reference]\nkind = \"analytic\"\n[resolution]\nladder = [642]\n[[variants]]\nname = \"a\"\n"
                 "spectral = { dissipation = \"none\" }\n",
                 "the case has no [spectral]");
  std::filesystem::remove_all(dir);
}

// Issue 37, defect 4: a value of the wrong TOML type, or NaN or inf, is
// refused with the file, the table and the key, not dropped or misread
// (alpha = "0.05" ran at alpha 0; expected_failure = 1 marked nothing; a
// NaN output day vanished; nan reached `sphsw cases --json` as invalid
// JSON), and [thresholds] particles must be on the ladder (else the
// campaign judges no run).
TEST(Catalog, WrongTypesAndNonFiniteValuesAreRefused) {
  const auto dir = std::filesystem::temp_directory_path() / "sphsw_catalog_types_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "typed.toml").string();
  // A valid entry, each probe replacing one line of it.
  const std::string good = "id = \"X\"\ntitle = \"t\"\nsource = \"s\"\n"
                           "[physics]\nmomentum = true\ncoriolis = true\ntopography = false\n"
                           "[parameters]\nu0 = 1.0\n"
                           "[[variants]]\nname = \"a\"\nalpha = 0.05\n"
                           "[run]\ndays = 5\noutput_days = [1, 5]\n"
                           "[reference]\nkind = \"analytic\"\n"
                           "[resolution]\nladder = [642, 2562]\n"
                           "[spectral]\ndissipation = \"diffusion\"\ncoefficient = 1.0e5\n"
                           "[solver]\neta = 1.0\n"
                           "[thresholds]\nparticles = 2562\nl2_h = 1e-3\nexpected_failure = \"why\"\n";
  auto replaced = [&](const std::string& line, const std::string& by) {
    const auto at = good.find(line + "\n");
    EXPECT_NE(at, std::string::npos) << line;
    return good.substr(0, at) + by + "\n" + good.substr(at + line.size() + 1);
  };
  std::ofstream(path) << good;
  const auto entry = load_catalog_file(path);
  ASSERT_EQ(entry.variants.size(), 1u);
  EXPECT_EQ(entry.variants[0].options.alpha, 0.05);
  EXPECT_EQ(entry.thresholds.particles, 2562u);
  EXPECT_EQ(entry.thresholds.expected_failure, "why");
  struct Probe {
    std::string line, by, message; // the message names the table and the key
  };
  const std::vector<Probe> probes = {
      {"alpha = 0.05", "alpha = \"0.05\"", "[[variants]] 'a': alpha must be a number, got the string '0.05'"},
      {"alpha = 0.05", "alpha = nan", "[[variants]] 'a': alpha must be a finite number, got the number nan"},
      {"alpha = 0.05", "perturbed = 1", "[[variants]] 'a': perturbed must be true or false, got the integer 1"},
      {"alpha = 0.05", "days = \"3\"", "[[variants]] 'a': days must be a number"},
      {"alpha = 0.05", "reference = 1", "[[variants]] 'a': reference must be a string"},
      {"alpha = 0.05", "parameters = { u0 = inf }", "[[variants]] 'a': parameters u0 must be a finite number"},
      {"alpha = 0.05", "output_days = [1, nan]", "[[variants]] 'a': output_days (every element) must be a finite number"},
      {"alpha = 0.05", "solver = { diffusion = nan }", "variant 'a': solver diffusion must be a finite number"},
      {"alpha = 0.05", "solver = { diffusion = true }", "variant 'a': solver option 'diffusion' must be a number or a name"},
      {"alpha = 0.05", "solver = 1.0e5", "variant 'a': solver must be a table"},
      {"u0 = 1.0", "u0 = -inf", "[parameters] u0 must be a finite number, got the number -inf"},
      {"u0 = 1.0", "u0 = \"1.0\"", "[parameters] u0 must be a number, got the string"},
      {"days = 5", "days = inf", "[run] days must be a finite number"},
      {"output_days = [1, 5]", "output_days = [1, nan, 5]", "[run] output_days (every element) must be a finite number"},
      {"output_days = [1, 5]", "output_days = [1, \"5\"]", "[run] output_days (every element) must be a number"},
      {"output_days = [1, 5]", "output_days = [1, 7]", "[run] output_days must lie in (0, days"},
      {"output_days = [1, 5]", "output_days = [5, 1]", "[run] output_days must be strictly increasing"},
      {"output_days = [1, 5]", "output_days = [1, 1, 5]", "[run] output_days must be strictly increasing"},
      {"momentum = true", "momentum = 1", "[physics] momentum must be true or false, got the integer 1"},
      {"kind = \"analytic\"", "kind = 1", "[reference] kind must be a string"},
      {"ladder = [642, 2562]", "ladder = [642, 2562.5]", "[resolution] ladder holds particle counts"},
      {"ladder = [642, 2562]", "ladder = [642, nan]", "[resolution] ladder holds particle counts"},
      {"coefficient = 1.0e5", "coefficient = nan", "[spectral] coefficient must be a finite number"},
      {"dissipation = \"diffusion\"", "dissipation = 2", "[spectral] dissipation must be a string"},
      {"eta = 1.0", "eta = nan", "[solver] eta must be a finite number"},
      {"particles = 2562", "particles = 10242", "[thresholds] particles = 10242 is not on [resolution] ladder (642, 2562)"},
      {"particles = 2562", "particles = \"2562\"", "[thresholds] particles holds particle counts"},
      {"particles = 2562", "particles = 2562.0", "[thresholds] particles holds particle counts"},
      {"l2_h = 1e-3", "l2_h = nan", "[thresholds] l2_h must be a finite number"},
      {"l2_h = 1e-3", "l2_h = \"1e-3\"", "[thresholds] l2_h must be a number"},
      {"expected_failure = \"why\"", "expected_failure = 1", "[thresholds] expected_failure (why the case is expected to fail) must be a string, got the integer 1"},
      {"expected_failure = \"why\"", "expected_failure = true", "[thresholds] expected_failure (why the case is expected to fail) must be a string"},
      {"expected_failure = \"why\"", "expected_failure = \"\"", "[thresholds] expected_failure must say why"},
  };
  for (const auto& p : probes) {
    SCOPED_TRACE(p.by);
    std::ofstream(path) << replaced(p.line, p.by);
    try {
      load_catalog_file(path);
      ADD_FAILURE() << "no error for " << p.by;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("catalog file " + path + ": ", 0), 0u) << what;
      EXPECT_NE(what.find(p.message), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
    }
  }
  std::filesystem::remove_all(dir);
}

// The spectral model's settings per case and variant (issue 32): W5 and W6
// run the Lawson RK4 (the leapfrog's time error made their ladders flat),
// GAL's unperturbed jet runs inviscid (its reference is the inviscid steady
// state), its perturbed jet with Galewsky's del^2 diffusion.
TEST(Catalog, SpectralSettingsFollowTheProblemEachVariantIsJudgedBy) {
  const auto w5 = catalog_entry("W5", catalog_directory());
  EXPECT_EQ(w5.spectral.scheme, "rk4");
  EXPECT_EQ(catalog_entry("W2", catalog_directory()).spectral.scheme, "si-leapfrog");
  const auto gal = catalog_entry("GAL", catalog_directory());
  ASSERT_EQ(gal.variants.size(), 2u);
  ASSERT_TRUE(gal.variants[0].spectral.has_value());
  EXPECT_EQ(gal.variants[0].name, "unperturbed");
  EXPECT_EQ(gal.variants[0].spectral->dissipation, "none");
  EXPECT_FALSE(gal.variants[1].spectral.has_value());
  EXPECT_EQ(gal.spectral.dissipation, "diffusion");
  EXPECT_EQ(gal.spectral.coefficient, 1.0e5);
}

// GAL's perturbed jet runs the SPH solver with Galewsky's del^2 diffusion,
// as its T256 reference has it (issue 32 item 5); the unperturbed jet, and
// every other case and variant, inviscid.
TEST(Catalog, OnlyGalPerturbedSetsDiffusion) {
  for (const auto& c : catalog()) {
    EXPECT_EQ(c.solver_options.count("diffusion"), 0u) << c.id;
    for (const auto& v : c.variants) {
      const bool gal_perturbed = c.id == "GAL" && v.name == "perturbed";
      EXPECT_EQ(v.solver_options.count("diffusion"), gal_perturbed ? 1u : 0u) << c.id << " " << v.name;
      if (gal_perturbed) {
        EXPECT_EQ(std::get<double>(v.solver_options.at("diffusion")), 1.0e5);
        // The same nu as the spectral model's, which makes the reference.
        EXPECT_EQ(c.spectral.dissipation, "diffusion");
        EXPECT_EQ(c.spectral.coefficient, 1.0e5);
      }
    }
  }
}

// [physics] forcing: optional (false unless given), a boolean, only with the
// momentum equation, and not for the spectral model (it has no sources).
TEST(Catalog, ForcingIsAnOptionalSwitchOfTheFullEquations) {
  for (const auto& c : catalog()) EXPECT_EQ(c.terms.forcing, c.id == "W4") << c.id;
  const auto dir = std::filesystem::temp_directory_path() / "sphsw_catalog_forcing_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "forced.toml").string();
  auto text = [](const std::string& momentum, const std::string& forcing, const std::string& tail) {
    return "id = \"X\"\ntitle = \"t\"\nsource = \"s\"\n[physics]\nmomentum = " + momentum +
           "\ncoriolis = true\ntopography = false\nforcing = " + forcing +
           "\n[run]\ndays = 1\noutput_days = [1]\n[reference]\nkind = \"unavailable\"\nreason = \"r\"\n"
           "[resolution]\nladder = [642]\n" + tail;
  };
  auto expect_failure = [&](const std::string& content, const std::string& key) {
    std::ofstream(path) << content;
    try {
      load_catalog_file(path);
      FAIL() << "no error for " << key;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  std::ofstream(path) << text("true", "true", "");
  EXPECT_TRUE(load_catalog_file(path).terms.forcing);
  expect_failure(text("false", "true", ""), "forcing = true needs momentum = true");
  expect_failure(text("true", "1", ""), "'forcing' must be a boolean");
  expect_failure(text("true", "true", "[spectral]\ndissipation = \"none\"\n"), "no source terms");
  std::filesystem::remove_all(dir);
}
