#include "tograsp/objects/category.hpp"

#include <algorithm>

#include "tograsp/core/error.hpp"
#include "tograsp_builtin_configs.hpp"

namespace tograsp::objects {

using core::InputError;

namespace {
std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}
}  // namespace

int Category::part_index(const std::string& part, const std::string& where) const {
  const auto it = std::find(parts.begin(), parts.end(), part);
  if (it == parts.end()) {
    throw InputError(where, name + " part '" + part + "'", "one of " + join(parts));
  }
  return static_cast<int>(it - parts.begin());
}

CategoryRegistry CategoryRegistry::from_config(const core::Config& config) {
  config.check_keys({"categories"});
  const core::Config all = config.section("categories");
  CategoryRegistry reg;
  for (const std::string& name : all.keys()) {
    const core::Config c = all.section(name);
    c.check_keys({"frame", "symmetry", "length", "parts", "metal", "tasks"});
    Category cat;
    cat.name = name;
    cat.frame = c.get<std::string>("frame");
    const core::Config sym = c.section("symmetry");
    sym.check_keys({"type", "axis"});
    cat.symmetry = geometry::parse_symmetry(sym.get<std::string>("type"),
                                            sym.get<std::string>("axis"), sym.where());
    const auto length = c.get<std::vector<double>>("length");
    if (length.size() != 2 || !(length[0] > 0) || !(length[1] > length[0])) {
      throw InputError(c.where("length"), "", "[min, max] in metres with 0 < min < max");
    }
    cat.min_length = length[0];
    cat.max_length = length[1];
    cat.parts = c.get<std::vector<std::string>>("parts");
    cat.tasks = c.get<std::vector<std::string>>("tasks");
    if (cat.parts.empty()) throw InputError(c.where("parts"), "", "at least one part");
    cat.metal = c.get_or<std::vector<std::string>>("metal", {});
    for (const auto& part : cat.metal) cat.part_index(part, c.where("metal"));
    if (cat.tasks.empty()) throw InputError(c.where("tasks"), "", "at least one task");
    reg.categories_.push_back(std::move(cat));
  }
  if (reg.categories_.empty()) throw InputError(all.where(), "", "at least one category");
  return reg;
}

CategoryRegistry CategoryRegistry::load(const std::filesystem::path& file) {
  return from_config(core::Config::load(file));
}

CategoryRegistry CategoryRegistry::builtin() {
  static const CategoryRegistry reg =
      from_config(core::Config::parse(builtin_configs::kCategories, "<builtin>/categories.yaml"));
  return reg;
}

const Category& CategoryRegistry::get(const std::string& name, const std::string& where) const {
  for (const auto& c : categories_) {
    if (c.name == name) return c;
  }
  throw InputError(where, "category '" + name + "'", "one of " + join(names()));
}

std::string CategoryRegistry::category_of_task(const std::string& task, const std::string& category,
                                               const std::string& where) const {
  auto has = [&](const Category& c) {
    return std::find(c.tasks.begin(), c.tasks.end(), task) != c.tasks.end();
  };
  if (!category.empty()) {
    if (!has(get(category))) throw InputError(where + " " + task, "", "a task of a " + category);
    return category;
  }
  std::vector<std::string> with;
  for (const auto& c : categories_)
    if (has(c)) with.push_back(c.name);
  if (with.empty()) throw InputError(where + " " + task, "", "a task of some category");
  if (with.size() > 1)
    throw InputError(where + " " + task, "", "--category: the task belongs to " + join(with));
  return with[0];
}

std::vector<std::string> CategoryRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& c : categories_) out.push_back(c.name);
  return out;
}

}  // namespace tograsp::objects
