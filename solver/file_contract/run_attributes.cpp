#include "solver/file_contract/run_attributes.hpp"

#include <string>

namespace sphsw::format {

namespace {

// The paper (or page) that describes the method behind a file's values.
std::string method_reference(const std::string& method) {
  if (method == "sph")
    return "Capecelatro, J. Comput. Phys. 356 (2018) 123-143 (SPH on the sphere; sphsw docs/design/method.md)";
  if (method == "spectral")
    return "sphsw spectral transform model (docs/design/spectral_model.md), transforms by libsharp: "
           "Reinecke and Seljebotn, Astron. Astrophys. 554 (2013) A112";
  return "the case's exact solution at the cell centres";
}

} // namespace

void add_identity(Attributes& a, const FileIdentity& id) {
  a.text["title"] = id.title;
  a.text["source"] = id.source;
  a.text["references"] = id.source + "; " + method_reference(id.method);
  a.text["case"] = id.case_id;
  for (const auto& [k, v] : id.parameters) a.numbers[k] = v;
  a.text["method"] = id.method;
  a.text["resolution"] = id.resolution;
}

void add_run_end(Attributes& a, double run_days, long steps) {
  a.numbers["run_days"] = run_days;
  a.numbers["steps"] = static_cast<double>(steps);
  a.numbers["completed"] = 1;
}

} // namespace sphsw::format
