#include "demo_config.hpp"

#include <string_view>
#include <utility>
#include <vector>

#include "tograsp/core/error.hpp"

namespace tograsp::cli {

namespace {

// A count from the demo config, at least 1.
int count(const core::Config& c, const std::string& key, int fallback) {
  const int v = c.get_or(key, fallback);
  if (v < 1) throw core::InputError(c.where(key), "", "at least 1");
  return v;
}

}  // namespace

DemoConfig read_demo_config(const core::Config& cfg) {
  cfg.check_keys({"objects", "grasps", "synth", "hops", "seg", "tog"});
  DemoConfig d;
  const core::Config o = cfg.section("objects");
  o.check_keys({"per_category", "sheet_columns"});
  d.per_category = count(o, "per_category", d.per_category);
  d.sheet_columns = count(o, "sheet_columns", d.sheet_columns);
  // Optional sections of positive counts: name, then key and field pairs.
  using Fields = std::vector<std::pair<std::string_view, int*>>;
  const std::vector<std::pair<std::string, Fields>> sections = {
      {"grasps",
       {{"per_object", &d.grasps_per_object}, {"task_per_object", &d.task_grasps_per_object}}},
      {"synth", {{"count", &d.synth_count}}},
      {"hops", {{"epochs", &d.hops_epochs}, {"batch", &d.hops_batch}}},
      {"seg", {{"epochs", &d.seg_epochs}, {"batch", &d.seg_batch}}},
      {"tog", {{"stability_per_object", &d.stability_per_object}, {"epochs", &d.tog_epochs}}}};
  for (const auto& [name, fields] : sections) {
    if (!cfg.has(name)) continue;
    const core::Config c = cfg.section(name);
    std::vector<std::string_view> keys;
    for (const auto& f : fields) keys.push_back(f.first);
    c.check_keys(keys);
    for (const auto& [key, field] : fields) *field = count(c, std::string(key), *field);
  }
  return d;
}

}  // namespace tograsp::cli
