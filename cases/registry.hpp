// The catalog: every case file registers a factory here at static
// initialisation, so adding a case is adding a file (cases/CMakeLists.txt
// builds cases/*.cpp as an object library, which keeps the registrars).
#pragma once

#include "cases/case.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sphsw {

using CaseFactory = std::function<std::unique_ptr<Case>(const CaseOptions&)>;

struct CaseEntry {
  std::string id;           // upper case
  std::string title;
  std::string availability; // empty when runnable, else why it is not
  CaseFactory make;         // empty when unavailable
};

// Registers a case; returns true so it can initialise a static.
bool register_case(CaseEntry entry);

// All registered cases, sorted by id.
std::vector<CaseEntry> case_catalog();

// Case by id (case-insensitive). Throws std::invalid_argument with a one-line
// message for an unknown or unavailable id or bad options.
std::unique_ptr<Case> make_case(const std::string& id, const CaseOptions& options);

} // namespace sphsw
