// W4: forced nonlinear system with a translating low
// (Williamson et al. 1992, section 3, case 4). Listed, not implemented: the
// case needs its forcing terms in the momentum and continuity equations,
// which are to be added only together with a residual test. The reason is
// the same text as reference.reason in w4.toml (a test checks it).
#include "cases/registry.hpp"

namespace sphsw {
namespace {

const bool registered = register_case(
    {"W4", "Forced nonlinear system with a translating low",
     "not implemented: needs the case's forcing terms in the solver, to be added only with a residual test", {}});

} // namespace
} // namespace sphsw
