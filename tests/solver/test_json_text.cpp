// What `sphsw cases --json` prints is valid JSON whatever the values
// (solver/file_contract/json_text.hpp): NaN and infinities, which JSON has
// no number for, are null, and every finite double reads back exactly.
#include "solver/file_contract/json_text.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

using sphsw::format::json_number;
using sphsw::format::json_string;

TEST(JsonText, NonFiniteNumbersAreNull) {
  EXPECT_EQ(json_number(std::nan("")), "null");
  EXPECT_EQ(json_number(HUGE_VAL), "null");
  EXPECT_EQ(json_number(-HUGE_VAL), "null");
}

TEST(JsonText, FiniteNumbersReadBackExactly) {
  for (const double x : {0.0, -0.0, 0.05, 1.5207963267948965, 38.61068276698372, 1e-300, 5e-324, 1.7976931348623157e308,
                         -2.5, 10242.0}) {
    const std::string s = json_number(x);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), x) << s; // exact: %.17g round-trips every double
    EXPECT_EQ(s.find_first_not_of("0123456789+-.e"), std::string::npos) << s; // JSON number characters only
  }
}

TEST(JsonText, StringsAreEscaped) {
  EXPECT_EQ(json_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(json_string("line\nnext\ttab\x01"), "\"line\\nnext\\ttab\\u0001\"");
}
