// Output days as a file's time axis must hold them: increasing and without
// repeats (docs/user/file_contract.md; validate score refuses any other
// axis). Every program that takes --output-days (sphsw run, sphsw
// reference, sphsw-spectral) puts the list it is given in that order, and
// says so when it had to, rather than refusing a list whose meaning is
// plain or writing a file no reader takes.
#pragma once

#include <string>
#include <vector>

namespace sphsw::format {

// Sorts 'days' and removes exact repeats. Returns the note a program prints
// when that changed the list ("--output-days 0.4,0.4,0.8 taken as 0.4,0.8
// (sorted, repeats removed)"), else "".
std::string make_output_days_increasing(std::vector<double>& days);

} // namespace sphsw::format
