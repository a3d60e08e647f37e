// The case catalog: one TOML file per case in cases/ (w1.toml ... lsb.toml),
// the one place of every fact about a case that is data: id, title, source,
// physics terms, parameters, named variants, run length and output days,
// reference kind, resolution ladder, pass/fail thresholds, solver settings
// and spectral-model settings. This file is its one parser; `sphsw cases
// --json` hands the same entries to the validation layer. The fields
// themselves (initial state, topography, exact solution) are the C++ case
// files' (case.hpp, registry.hpp). docs/user/cases.md describes the format.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace sphsw {

// Which terms of the shallow water equations a case switches on. A case that
// does not need a term must not pay for it (no topography where hs = 0, no
// momentum equation for pure advection).
struct PhysicsTerms {
  bool momentum = true;   // false: particles follow the prescribed wind
  bool coriolis = true;
  bool topography = false;
  // Source terms of a forced case (W4): the case's momentum_forcing and
  // depth_forcing (case.hpp) are added to the equations. Optional in the
  // catalog, default false.
  bool forcing = false;
};

// The options that select a variant of a case (sphsw run --alpha,
// --perturbed); a case rejects those it does not take (std::invalid_argument).
struct CaseOptions {
  std::optional<double> alpha;      // rotation angle [rad], W1/W2/W3/LSB
  std::optional<bool> perturbed;    // GAL
  // A variant by name (sphsw run --variant): needed for the variants of
  // other [parameters] (e.g. W2 "u0 doubled"), which alpha and perturbed
  // cannot select; its alpha and perturbed apply unless given.
  std::optional<std::string> variant = std::nullopt; // (initialised: the factories brace-initialise the rest)
};

enum class ReferenceKind { analytic, spectral, unavailable };
std::string reference_kind_name(ReferenceKind k);

// The spectral transform model's settings for a case ([spectral]): a case
// with the table is one the model runs (sphsw-spectral, and the campaigns'
// second method); 'dissipation' is its default dissipation.
struct CatalogSpectral {
  bool supported = false;
  std::string dissipation = "none";  // none | stswm-hyperdiffusion | diffusion
  double coefficient = 0;            // diffusion: nu [m^2/s]
  // The default time scheme: si-leapfrog (STSWM's) or rk4 (Lawson RK4,
  // whose time error stays below the truncation error of the campaigns'
  // ladders; docs/measurements/spectral_verification.md).
  std::string scheme = "si-leapfrog";
};

// A value of a [solver] setting: a number, or a name (e.g. a kernel).
using SettingValue = std::variant<double, std::string>;

struct CatalogVariant {
  std::string name;            // "alpha=pi/2", "perturbed", "default"
  CaseOptions options;         // what make_case gets for this variant
  double days = 0;             // run length (the case's unless overridden)
  std::vector<double> output_days;
  ReferenceKind reference = ReferenceKind::analytic;
  // Case parameters this variant sets instead of the case's [parameters]
  // (`parameters = { u0 = ... }` in its [[variants]] entry); a variant with
  // any is selected by name only (its options hold the name).
  std::map<std::string, double> parameters;
  // The spectral model's dissipation for this variant where it differs from
  // the case's [spectral] (`spectral = { dissipation = "none" }` in its
  // entry: GAL's unperturbed jet is judged against the inviscid steady
  // state, its perturbed one against a reference with del^2 diffusion).
  std::optional<CatalogSpectral> spectral;
  // Whether the case's [thresholds] judge this variant (`judged = false` in
  // its entry: GAL's perturbed jet, whose limits are not the balance test's).
  // A key of the variant, not of [thresholds], so that older solvers, which
  // ignore unknown variant keys, still read the catalog (validate compare
  // runs BASE's solver on HEAD's catalog).
  bool judged = true;
  // Solver settings of this variant alone (`solver = { diffusion = 1.0e5 }`
  // in its entry: GAL's perturbed jet runs with Galewsky et al.'s del^2
  // diffusion, as its T256 reference does, the unperturbed one is judged
  // inviscid). Applied after the case's [solver] table, before the command
  // line (apply_catalog_settings()); keys as in [solver].
  std::map<std::string, SettingValue> solver_options;

  // A file-name fragment: "alpha0.05", "perturbed1", else the name with
  // anything but [A-Za-z0-9.=-] replaced by '_' (appended to the alpha or
  // perturbed part for a variant of other parameters). Names run folders and
  // stored analytic references.
  std::string slug() const;
  // Whether a case made with 'resolved' options is this variant.
  bool matches(const CaseOptions& resolved) const;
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
  // The first is the case's default (what `sphsw run --case ID` runs); empty
  // for unavailable cases.
  std::vector<CatalogVariant> variants;
  double days = 0;
  std::vector<double> output_days;
  ReferenceKind reference = ReferenceKind::unavailable;
  std::string unavailable_reason;        // for ReferenceKind::unavailable
  std::vector<std::size_t> ladder;
  CatalogThresholds thresholds;
  // Solver settings the case is to be run with where they differ from the
  // solver's defaults (e.g. W1's eta), by option name without the dashes;
  // the solver applies them (solver/run/run_settings.hpp).
  std::map<std::string, SettingValue> solver_options;
  CatalogSpectral spectral;
  // Methods ("sph", "spectral") whose resolution ladder of this case is
  // expected not to converge against its reference ([saturates]), and why:
  // the campaign then reports "saturates" instead of failing it.
  std::map<std::string, std::string> saturates;

  bool available() const { return reference != ReferenceKind::unavailable; }
  // The variant a case made with these (resolved) options is, if any.
  const CatalogVariant* variant_of(const CaseOptions& resolved) const;
  // The entry a case made with 'options' reads: options.variant's parameters
  // in place of the case's, and its alpha and perturbed filled into
  // 'options' where not given. Throws std::invalid_argument for an unknown
  // variant, a parameter the case does not have, or an alpha/perturbed that
  // contradicts the named variant.
  CatalogEntry with_variant(CaseOptions& options) const;
};

// The directory of the catalog: $SPHSW_CATALOG_DIR if set, else the source
// tree's cases/ if it exists (compile definition SPHSW_SOURCE_CATALOG_DIR),
// else the installed share/sphsw/cases.
std::string catalog_directory();

// Reads one file; throws std::runtime_error naming the file and the key.
CatalogEntry load_catalog_file(const std::string& path);

// Every *.toml in 'directory', sorted by id (W1..W7 in order, then GAL, LSB).
std::vector<CatalogEntry> load_catalog(const std::string& directory = catalog_directory());

// The entry of one case (id case-insensitive). Throws std::invalid_argument
// "unknown case 'X' (known: W1, ...)" for an id the catalog does not have.
CatalogEntry catalog_entry(const std::string& id, const std::string& directory = catalog_directory());

} // namespace sphsw
