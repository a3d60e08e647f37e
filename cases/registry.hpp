// The C++ half of the catalog: every case file registers the factory of its
// fields here, by id, at static initialisation, so adding a case is adding
// a TOML file and a C++ file (cases/CMakeLists.txt builds cases/*.cpp into a
// library linked whole, which keeps the registrars). Unavailable cases
// (reference kind "unavailable") are TOML files only.
#pragma once

#include "cases/case.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sphsw {

// Makes the case from its catalog entry and the options as given: fills in
// the defaults (the entry's first variant, case_options.hpp) and rejects the
// options the case does not take (std::invalid_argument, one line).
using CaseFactory = std::function<std::unique_ptr<Case>(const CatalogEntry&, const CaseOptions&)>;

// Registers a case's factory; returns true so it can initialise a static.
bool register_case(const std::string& id, CaseFactory make);

// The ids with a factory, sorted.
std::vector<std::string> registered_cases();

// The case of a catalog entry. Throws std::invalid_argument with a one-line
// message for an unavailable case, one without a C++ file, or bad options.
std::unique_ptr<Case> make_case(const CatalogEntry& entry, const CaseOptions& options);

// The same by id (case-insensitive), from the catalog in catalog_directory().
std::unique_ptr<Case> make_case(const std::string& id, const CaseOptions& options);

} // namespace sphsw
