// A number as text that reads back as the same double, for attributes and
// messages that a user may paste back onto a command line.
#pragma once

#include <string>

namespace sphsw::format {

// The fewest significant digits, at least 'min_digits', whose %g text
// reads back as x (0.4, not 0.40000000000000002; 0.4000001, not 0.4).
std::string round_trip_number(double x, int min_digits = 1);

} // namespace sphsw::format
