// W7: analysed 500 hPa flow (Williamson et al. 1992, section 3, case 7).
// Listed as unavailable, with its reason, so that every listing and report
// shows its row; the text is reference.reason in w7.toml (a test checks it).
#include "cases/registry.hpp"

namespace sphsw {
namespace {

const bool registered = register_case(
    {"W7", "Analysed 500 hPa flow (21 December 1978, 16 January 1979, 9 January 1979)",
     "needs the ECMWF analysed 500 hPa fields of December 1978 / January 1979, which cannot be had here", {}});

} // namespace
} // namespace sphsw
