#pragma once
// The simulated execution benchmark (docs/results.md, `tograsp bench tog`): for novel objects
// and each task, a simulated view beside a tag, the robot side, and the chosen grasp executed
// with the MuJoCo lift-and-shake trial on the true mesh. Success: held through the shake with
// both fingers on parts the task allows (the task rules of configs/rules.yaml on the mesh's
// part labels). Methods compared on the same views and candidates:
//   ours       TOG-T x TOG-S, valid when both >= 0.5 (the paper);
//   stability  TOG-S alone, task ignored (a GPD-like task-agnostic choice);
//   random     a random collision-free candidate whose closing region holds visible points
//              with a normal inside the friction cone of the closing axis (antipodal-looking).
#include <cstdint>
#include <string>
#include <vector>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/grasp/rules.hpp"
#include "tograsp/objects/category.hpp"
#include "tograsp/robot/select.hpp"
#include "tograsp/robot/simulate.hpp"

namespace tograsp::eval {

inline const std::vector<std::string> kMethods = {"ours", "stability", "random"};

struct BenchObject {
  std::string id, category, source;  // source: "procedural" or "ycb"
  geometry::Mesh mesh;               // canonical frame, part labels of the category
};

struct Trial {
  std::string object, category, source, task, method;
  int view = 0;
  bool selected = false, held = false, on_task = false;
  std::string outcome;  // the lift trial's, or "no grasp"
  float task_score = 0, stability = 0;
};

struct ExecutionOptions {
  int views = 1;            // per object and task, each with its own yaw
  double max_yaw_deg = 30;  // placing error: yaw uniform in [-max, max]
  robot::CandidateOptions candidates;
  std::uint64_t seed = 1;
  grasp::Gripper gripper = grasp::Gripper::builtin();  // its TOG-S: Gripper::folder("togs")
};

// Runs every object x task x view x method; `models` holds togt/ and togs/. Throws InputError
// for missing models or an object without part labels.
std::vector<Trial> run_execution(const std::vector<BenchObject>& objects,
                                 const objects::CategoryRegistry& categories,
                                 const grasp::Rules& rules, const std::filesystem::path& models,
                                 const ExecutionOptions& options);

// Wilson score interval (95 %) of k successes in n trials.
std::pair<double, double> wilson(int k, int n);

// One row per source, category, task and method, then one per source and method: trials,
// grasp selected, held, fingers on the task's parts, success with its 95 % interval.
std::string execution_markdown(const std::vector<Trial>& trials);

// Part labels for a mesh without them: `boxes` gives, per category part, the range of the
// bounding box (fractions along an axis) its faces' centroids fall in; the first match wins and
// unmatched faces take the part `rest`. Throws InputError naming `where` for unknown parts.
struct PartBox {
  std::string part;
  int axis = 0;
  double from = 0, to = 1;
};
void label_parts(geometry::Mesh& mesh, const objects::Category& category,
                 const std::vector<PartBox>& boxes, const std::string& rest,
                 const std::string& where);

}  // namespace tograsp::eval
