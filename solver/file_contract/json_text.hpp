// JSON text of single values, for what the programs print for machines
// (`sphsw cases --json`, read by the validation layer): whatever the value,
// the text is valid JSON (RFC 8259).
#pragma once

#include <string>

namespace sphsw::format {

// A JSON string: quotes, backslashes and control characters escaped.
std::string json_string(const std::string& s);

// A JSON number that reads back as the same double (%.17g); null for NaN
// and infinities, which JSON has no number for (Python's json would print
// NaN, which no strict reader takes).
std::string json_number(double v);

} // namespace sphsw::format
