// The declarative catalog: one TOML file per case in cases/ (w1.toml ...
// lsb.toml) with what users browse and campaigns iterate over: id, title,
// source, physics terms, parameters, named variants, run length and output
// days, reference kind, resolution ladder and pass/fail thresholds. The
// fields themselves stay in the C++ case files (registry.hpp);
// tests/cases/test_catalog.cpp checks that both agree.
#pragma once

#include "cases/case.hpp"

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace sphsw {

enum class ReferenceKind { analytic, spectral, unavailable };
std::string reference_kind_name(ReferenceKind k);

struct CatalogVariant {
  std::string name;            // "alpha=pi/2", "perturbed", "default"
  CaseOptions options;         // what make_case gets for this variant
  double days = 0;             // run length (the case's unless overridden)
  std::vector<double> output_days;
  ReferenceKind reference = ReferenceKind::analytic;
};

struct CatalogThresholds {
  std::size_t particles = 0;             // N at which they apply (0: none given)
  std::map<std::string, double> limits;  // metric -> upper bound, e.g. l2_h
  std::string expected_failure;          // non-empty: a known failure, and why
};

struct CatalogEntry {
  std::string id, title, source;
  std::string file;                      // the TOML file it came from
  PhysicsTerms terms;
  std::map<std::string, double> parameters;
  std::vector<CatalogVariant> variants;  // empty for unavailable cases
  double days = 0;
  std::vector<double> output_days;
  ReferenceKind reference = ReferenceKind::unavailable;
  std::string unavailable_reason;        // for ReferenceKind::unavailable
  std::vector<std::size_t> ladder;
  CatalogThresholds thresholds;
  // Solver settings the case is to be run with where they differ from the
  // solver's defaults (e.g. W1's eta), by option name without the dashes.
  std::map<std::string, double> solver_options;

  bool available() const { return reference != ReferenceKind::unavailable; }
};

// The directory of the catalog: $SPHSW_CATALOG_DIR if set, else the source
// tree's cases/ if it exists (compile definition SPHSW_SOURCE_CATALOG_DIR),
// else the installed share/sphsw/cases.
std::string catalog_directory();

// Reads one file; throws std::runtime_error naming the file and the key.
CatalogEntry load_catalog_file(const std::string& path);

// Every *.toml in 'directory', sorted by id (W1..W7 in order, then GAL, LSB).
std::vector<CatalogEntry> load_catalog(const std::string& directory = catalog_directory());

} // namespace sphsw
