#pragma once
// The object categories of configs/categories.yaml (bottle, knife, spoon by default).
#include <filesystem>
#include <string>
#include <vector>

#include "tograsp/core/config.hpp"
#include "tograsp/geometry/symmetry.hpp"

namespace tograsp::objects {

struct Category {
  std::string name;
  std::string frame;  // prose description of the canonical frame
  geometry::Symmetry symmetry;
  double min_length = 0, max_length = 0;  // metres, longest extent
  std::vector<std::string> parts;
  // Parts made of bare metal in nearly every real object (a knife's blade): rendered grey, so
  // that images tell them apart by what they look like and not only by their shape.
  std::vector<std::string> metal;
  std::vector<std::string> tasks;

  // Index of `part` in parts, or throws InputError naming `where`.
  int part_index(const std::string& part, const std::string& where) const;
};

class CategoryRegistry {
 public:
  // The categories built into the binary (configs/categories.yaml at build time).
  static CategoryRegistry builtin();
  // Reads a categories file; unknown keys, wrong types, empty part or task lists, duplicate
  // names and bad length ranges throw InputError naming the file and key.
  static CategoryRegistry from_config(const core::Config& config);
  static CategoryRegistry load(const std::filesystem::path& file);

  // Throws InputError "<where>: category '<name>': expected one of bottle, knife, spoon".
  const Category& get(const std::string& name, const std::string& where = "--category") const;
  // The category of `task`: `category` when it has the task, or, when `category` is empty, the
  // only category that has it. Throws InputError naming `where` otherwise.
  std::string category_of_task(const std::string& task, const std::string& category,
                               const std::string& where = "--task") const;
  const std::vector<Category>& all() const { return categories_; }
  std::vector<std::string> names() const;

 private:
  std::vector<Category> categories_;
};

}  // namespace tograsp::objects
