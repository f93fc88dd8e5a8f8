#pragma once
// Human activity image sets labelled with tasks, GUN-71 style: a folder of images and one label
// file, a line per image, "<image path relative to the folder> <grasp type id> <task>" (the
// path may hold spaces; '#' starts a comment). `synth generate --activity` writes this layout.
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace tograsp::dataset {

struct ActivityImage {
  std::filesystem::path image;  // absolute or relative to the working directory
  int grasp_type = 0;           // the set's grasp taxonomy index (GUN-71: 0-70)
  std::string task;
  int line = 0;  // in the label file
};

// Throws InputError naming file:line for a malformed line, a missing image, a negative grasp
// type or a task outside `tasks` (unless empty), and when no image is listed.
std::vector<ActivityImage> read_activity_labels(const std::filesystem::path& images,
                                                const std::filesystem::path& labels,
                                                const std::set<std::string>& tasks = {});

}  // namespace tograsp::dataset
