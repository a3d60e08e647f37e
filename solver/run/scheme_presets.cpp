#include "solver/run/scheme_presets.hpp"

#include "solver/file_contract/number_text.hpp"

#include <stdexcept>

namespace sphsw {

namespace {

std::vector<SchemePreset> make_presets() {
  return {
      // The options' defaults (scheme_options.hpp, simulation.hpp): the
      // least-squares gradient and continuity depth, remapped onto the fixed
      // reference set every 10 steps by twicing MLS. Not purely Lagrangian.
      {"remapped",
       "the default: least-squares gradient, continuity depth, remap onto the reference set every 10 steps",
       {}},
      // The seed paper's purely Lagrangian SPH (Capecelatro 2018) as far as
      // its abstract and the SPH literature it builds on let it be
      // reconstructed (docs/design/method.md, "Schemes"): summation depth
      // h_i = sum_j m_j W_ij, the kernel-gradient (symmetric) pressure force
      // -g sum_j m_j grad_i W_ij, Monaghan's artificial viscosity with his
      // standard alpha = 1, beta = 2 and no switch, no remap, and Shepard
      // (normalised kernel) output. The kernel, eta and time integrator are
      // the project's.
      {"paper",
       "the seed paper's purely Lagrangian SPH, reconstructed: summation depth, kernel gradient, Monaghan "
       "viscosity (1, 2), no remap",
       {{"depth", "summation"},
        {"gradient", "symmetric"},
        {"viscosity", "1"},
        {"viscosity-beta", "2"},
        {"viscosity-switch", "none"},
        {"remap-every", "0"},
        {"output-reconstruction", "shepard"}}},
      // The default before the least-squares scheme (summation_sph_scheme()
      // of scheme_options.hpp, which a test keeps equal to this): summation
      // depth, corrected gradient, switched viscosity, no remap.
      {"summation",
       "the former default, purely Lagrangian: summation depth, corrected gradient, switched viscosity, no remap",
       {{"depth", "summation"},
        {"gradient", "corrected"},
        {"viscosity", "1"},
        {"remap-every", "0"},
        {"output-reconstruction", "shepard"}}},
  };
}

// Options that are no part of a scheme: the resolution, and intervals that
// change no result.
bool is_scheme_option(const SettingOption& o) {
  return !o.attribute.empty() && o.name != "particles" && o.name != "diagnostics-every";
}

// A value as the command line takes it back: names as they are, numbers
// with the fewest digits that read back as the same double (0.4000001 is
// no 0.4).
std::string exact_text(const SettingOption& o, const RunSettings& s) {
  const SettingValue v = o.get(s);
  return o.is_name ? std::get<std::string>(v) : format::round_trip_number(std::get<double>(v));
}

} // namespace

const std::vector<SchemePreset>& scheme_presets() {
  static const std::vector<SchemePreset> all = make_presets();
  return all;
}

const SchemePreset* find_scheme_preset(const std::string& name) {
  for (const auto& p : scheme_presets())
    if (p.name == name) return &p;
  return nullptr;
}

std::string scheme_preset_names() {
  std::string out;
  for (const auto& p : scheme_presets()) out += (out.empty() ? "" : " | ") + p.name;
  return out;
}

const std::string& default_scheme_preset() { return scheme_presets().front().name; }

void apply_scheme_preset(RunSettings& s, const SchemePreset& preset) {
  for (const auto& [name, text] : preset.settings) {
    const SettingOption* o = find_setting_option(name);
    if (!o) throw std::logic_error("scheme preset " + preset.name + ": no option " + name);
    o->set(s, o->parse(text));
  }
}

std::string scheme_departures(const RunSettings& s, const SchemePreset& preset) {
  RunSettings base;
  apply_scheme_preset(base, preset);
  std::string out;
  for (const auto& o : setting_options()) {
    if (!is_scheme_option(o) || o.get(s) == o.get(base)) continue;
    out += (out.empty() ? "" : ", ") + o.name + "=" + exact_text(o, s);
  }
  return out.empty() ? "none" : out;
}

} // namespace sphsw
