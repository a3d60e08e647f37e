#include "reference/format/run_attributes.hpp"

namespace sphsw::format {

void add_identity(Attributes& a, const FileIdentity& id) {
  a.text["title"] = id.title;
  a.text["source"] = id.source;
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
