#pragma once
// Training and evaluation samples for TOG-T and TOG-S from a mesh library (docs/tog.md).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tograsp/core/rng.hpp"
#include "tograsp/grasp/gripper.hpp"
#include "tograsp/nets/tog.hpp"
#include "tograsp/objects/category.hpp"
#include "tograsp/objects/library.hpp"

namespace tograsp::nets {

// TOG-S: every candidate labelled by `tograsp stability label` (<lib>/stability/) on the
// objects of `split` ("" for all), label = held in the MuJoCo trial. Throws InputError when
// none is found.
TogData stability_data(const objects::Library& lib, const std::string& split,
                       const grasp::Gripper& gripper = grasp::Gripper::builtin());

// Where `tograsp stability views` writes a gripper's view labels in a library:
// stability-views/ (stability-views-<name>/ for another gripper; the library skips both).
inline std::string views_folder(const grasp::Gripper& gripper) {
  return gripper.folder("stability-views");
}

// TOG-S on what the robot side sees: the labels of `tograsp stability views`
// (<lib>/<views_folder>/<category>/<id>.jsonl, each line a view's candidate; <id>/view<k>.binvox
// that view's object grid) of the objects of `split`, label = held. Throws InputError when none
// is found, for malformed files or for labels of another gripper.
TogData view_stability_data(const objects::Library& lib, const std::string& split,
                            const grasp::Gripper& gripper = grasp::Gripper::builtin());

// Appends `more`'s grids and samples to `d` (sample grid indices shifted).
void append(TogData& d, const TogData& more);

// Task grasps per object ("category/id") and task, object frame.
using TaskGrasps = std::map<std::string, std::map<std::string, std::vector<grasp::SurfaceGrasp>>>;

// The human grasps of `grasps plan --task T` runs: <dir>/<task>/<category>/<id>.jsonl, g of
// each hand (grasp/representation.hpp). Throws InputError for malformed files.
TaskGrasps planned_task_grasps(const objects::Library& lib, const std::filesystem::path& dir,
                               const objects::CategoryRegistry& categories);
// The grasps of a `tograsp mine` run: <dir>/grasps/<category>/<task>.jsonl, on the retrieved
// meshes. Throws InputError for malformed files or meshes the library lacks.
TaskGrasps mined_task_grasps(const objects::Library& lib, const std::filesystem::path& dir,
                             const objects::CategoryRegistry& categories);

// Keeps at most `max_per_object` grasps of each object and task, a seeded random subset (0:
// all). Mined grasps pile up on the typical meshes that retrieval favours (one spoon held 546
// of 3 546); capped, TOG-T learns from more shapes (docs/tog.md). Throws InputError if < 0.
void cap_task_grasps(TaskGrasps& grasps, int max_per_object, core::Rng& rng);

// TOG-T samples on the objects of `split` ("" for all) that have task grasps. For each object
// and each task of its category: the task's grasps are positives; negatives are the same
// object's grasps of its other tasks, and `random` grasps at surface points farther than 3 cm
// from every contact of the task, each with the roll and offset of one of the object's grasps
// (so that place, not a palm's offset, tells them apart). Throws
// InputError when no object has task grasps.
TogData task_data(const objects::Library& lib, const TaskGrasps& grasps, const std::string& split,
                  const objects::CategoryRegistry& categories,
                  const std::vector<std::string>& tasks, int random, core::Rng& rng);

// Per face of `mesh` (object frame, on `grid`): the largest probability the model gives a grasp
// at the face's centre along its normal, over `rolls` rolls evenly spread and the `offsets`
// (metres). `task`: TogModel::task_index for TOG-T, -1 for TOG-S. The grid term is encoded
// once and every face's grasps are scored in batches.
std::vector<float> face_scores(const TogModel& model, const geometry::Mesh& mesh,
                               const geometry::VoxelGrid& grid, int task, int rolls = 8,
                               const std::vector<double>& offsets = {-0.02, 0.0, 0.02});

// Every task of the registry, sorted: the one-hot of TOG-T.
std::vector<std::string> all_tasks(const objects::CategoryRegistry& categories);

}  // namespace tograsp::nets
