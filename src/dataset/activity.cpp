#include "tograsp/dataset/activity.hpp"

#include <regex>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"

namespace tograsp::dataset {

namespace fs = std::filesystem;
using core::InputError;

std::vector<ActivityImage> read_activity_labels(const fs::path& images, const fs::path& labels,
                                                const std::set<std::string>& tasks) {
  std::istringstream in(core::read_file(labels));
  std::vector<ActivityImage> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::string where = labels.string() + ":" + std::to_string(n);
    line = line.substr(0, line.find('#'));
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    // The last two fields are the grasp type and the task; the path is everything before.
    static const std::regex kLine(R"(^\s*(.*\S)\s+(\S+)\s+(\S+)\s*$)");
    std::smatch m;
    if (!std::regex_match(line, m, kLine))
      throw InputError(where, "", "'<image> <grasp type id> <task>'");
    ActivityImage a;
    a.line = n;
    a.task = m[3];
    const std::string type = m[2];
    std::size_t used = 0;
    try {
      a.grasp_type = std::stoi(type, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != type.size() || a.grasp_type < 0)
      throw InputError(where, "grasp type '" + type + "'", "a non-negative integer");
    a.image = images / m[1].str();
    if (!tasks.empty() && !tasks.count(a.task)) {
      std::string known;
      for (const auto& t : tasks) known += (known.empty() ? "" : ", ") + t;
      throw InputError(where, "task '" + a.task + "'", "one of " + known);
    }
    if (!fs::is_regular_file(a.image))
      throw InputError(where, a.image.string(), "an existing image file");
    out.push_back(std::move(a));
  }
  if (out.empty()) throw InputError(labels.string(), "", "at least one labelled image");
  return out;
}

}  // namespace tograsp::dataset
