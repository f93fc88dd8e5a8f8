#include "tograsp/grasp/rules.hpp"

#include <algorithm>
#include <cmath>

#include "tograsp/core/error.hpp"
#include "tograsp_builtin_configs.hpp"

namespace tograsp::grasp {

using core::InputError;

bool PartRule::allows(int part, const Eigen::Vector3d& point, const Eigen::Vector3d& lo,
                      const Eigen::Vector3d& hi) const {
  if (part < 0 || part >= static_cast<int>(allowed.size()) || !allowed[part]) return false;
  if (region_axis < 0) return true;
  const double span = hi[region_axis] - lo[region_axis];
  const double t = span > 0 ? (point[region_axis] - lo[region_axis]) / span : 0.0;
  return t >= region_from && t <= region_to;
}

bool PartRule::allows_approach(const Eigen::Vector3d& palm_normal) const {
  if (!approach) return true;
  return std::acos(std::clamp(palm_normal.normalized().dot(*approach), -1.0, 1.0)) <=
         approach_within;
}

namespace {

PartRule parse_rule(const core::Config& c, const objects::Category& cat, const std::string& name) {
  c.check_keys({"touch", "avoid", "region", "approach"});
  PartRule r;
  r.name = name;
  const bool touch = c.has("touch"), avoid = c.has("avoid");
  if (touch == avoid) throw InputError(c.where(), "", "exactly one of touch or avoid");
  r.allowed.assign(cat.parts.size(), avoid);
  for (const auto& part : c.get<std::vector<std::string>>(touch ? "touch" : "avoid")) {
    r.allowed[cat.part_index(part, c.where(touch ? "touch" : "avoid"))] = touch;
  }
  if (c.has("region")) {
    const core::Config g = c.section("region");
    g.check_keys({"axis", "from", "to"});
    const std::string axis = g.get<std::string>("axis");
    if (axis != "x" && axis != "y" && axis != "z")
      throw InputError(g.where("axis"), "", "x, y or z");
    r.region_axis = axis[0] - 'x';
    r.region_from = g.get<double>("from");
    r.region_to = g.get<double>("to");
    if (!(r.region_from >= 0 && r.region_to <= 1 && r.region_from < r.region_to)) {
      throw InputError(g.where(), "from, to", "0 <= from < to <= 1");
    }
  }
  if (c.has("approach")) {
    const core::Config a = c.section("approach");
    a.check_keys({"axis", "within_deg"});
    const auto axis = a.get<std::vector<double>>("axis");
    if (axis.size() != 3 || Eigen::Vector3d(axis[0], axis[1], axis[2]).norm() < 1e-9) {
      throw InputError(a.where("axis"), "", "a non-zero 3-vector");
    }
    r.approach = Eigen::Vector3d(axis[0], axis[1], axis[2]).normalized();
    const double within = a.get<double>("within_deg");
    if (!(within > 0 && within <= 180))
      throw InputError(a.where("within_deg"), "", "an angle in (0, 180]");
    r.approach_within = within * M_PI / 180;
  }
  return r;
}

}  // namespace

Rules Rules::from_config(const core::Config& config, const objects::CategoryRegistry& categories) {
  config.check_keys({"realistic", "tasks"});
  Rules rules;
  const core::Config realistic = config.section("realistic");
  for (const auto& cname : realistic.keys()) {
    const auto& cat = categories.get(cname, realistic.where(cname));
    rules.rules_[{cname, kRealistic}] = parse_rule(realistic.section(cname), cat, kRealistic);
  }
  const core::Config tasks = config.section("tasks");
  for (const auto& task : tasks.keys()) {
    const core::Config t = tasks.section(task);
    for (const auto& cname : t.keys()) {
      const auto& cat = categories.get(cname, t.where(cname));
      if (std::find(cat.tasks.begin(), cat.tasks.end(), task) == cat.tasks.end()) {
        throw InputError(t.where(cname), "task " + task,
                         "a task the category lists in categories.yaml");
      }
      rules.rules_[{cname, task}] = parse_rule(t.section(cname), cat, task);
    }
  }
  for (const auto& cat : categories.all()) {
    for (const auto& task : cat.tasks) {
      if (!rules.rules_.count({cat.name, task})) {
        throw InputError(config.where("tasks"), task + "." + cat.name,
                         "a rule for every task of every category");
      }
    }
  }
  return rules;
}

Rules Rules::builtin(const objects::CategoryRegistry& categories) {
  return from_config(core::Config::parse(builtin_configs::kRules, "<builtin>/rules.yaml"),
                     categories);
}

const PartRule& Rules::get(const objects::Category& category, const std::string& task) const {
  const std::string key = task.empty() ? kRealistic : task;
  const auto it = rules_.find({category.name, key});
  if (it != rules_.end()) return it->second;
  std::string tasks;
  for (const auto& t : category.tasks) tasks += (tasks.empty() ? "" : ", ") + t;
  throw InputError("--task", "'" + key + "' for " + category.name,
                   key == kRealistic ? "a realistic rule in rules.yaml" : "one of " + tasks);
}

}  // namespace tograsp::grasp
