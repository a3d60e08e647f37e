#include "solver/sph_scheme.hpp"

#include <stdexcept>

namespace sphsw {

PressureGradient pressure_gradient_from_name(const std::string& name) {
  if (name == "symmetric") return PressureGradient::symmetric;
  if (name == "corrected") return PressureGradient::corrected;
  throw std::invalid_argument("unknown pressure gradient '" + name + "' (known: symmetric, corrected)");
}

std::string pressure_gradient_name(PressureGradient g) {
  return g == PressureGradient::symmetric ? "symmetric" : "corrected";
}

ViscositySwitch viscosity_switch_from_name(const std::string& name) {
  if (name == "none") return ViscositySwitch::none;
  if (name == "balsara") return ViscositySwitch::balsara;
  if (name == "reconstruction") return ViscositySwitch::reconstruction;
  throw std::invalid_argument("unknown viscosity switch '" + name + "' (known: reconstruction, balsara, none)");
}

std::string viscosity_switch_name(ViscositySwitch v) {
  switch (v) {
  case ViscositySwitch::none: return "none";
  case ViscositySwitch::balsara: return "balsara";
  default: return "reconstruction";
  }
}

} // namespace sphsw
