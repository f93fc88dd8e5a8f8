#pragma once
// The simulated execution benchmark (docs/results.md, `tograsp bench tog`): for novel objects
// and each task, a simulated view beside a tag, the robot side, and the chosen grasp executed
// with the MuJoCo lift-and-shake trial on the true mesh. Success: held through the shake with
// both fingers on parts the task allows (the task rules of configs/rules.yaml on the mesh's
// part labels). Methods compared on the same views and candidates:
//   ours            TOG-T x TOG-S, valid when both >= 0.5 (the paper), TOG-T the release one
//                   (<models>/togt, trained on grasps mined from images);
//   ours+fallback   the same, and when no candidate is valid the best product among the
//                   task-suitable ones (robot::CandidateOptions::fallback);
//   ours-gated      valid as ours, ranked by TOG-S alone (robot::CandidateOptions::gate);
//   truth, truth+fallback   the same with <models>/togt-truth, TOG-T trained on ground-truth
//                   task grasps (what mining could give at best); left out without it;
//   stability       TOG-S alone, task ignored (a GPD-like task-agnostic choice);
//   random          a random collision-free candidate whose closing region holds visible points
//                   with a normal inside the friction cone of the closing axis (antipodal-looking);
// and the bound on them all:
//   oracle          some candidate of the view succeeds: every method's choice, then up to
//                   ExecutionOptions::oracle_sample feasible candidates (free of the scene, in
//                   the approach cone) in a random order, those with both fingers on the task's
//                   parts executed until one succeeds.
// Robust figures (sim/execution.hpp): each chosen grasp is also executed
// ExecutionOptions::trials times as a calibrated robot would, off the chosen pose by draws of
// ExecutionOptions::errors (the same draws for every method of a view), and scored by the share
// that succeed. The robust oracle picks the view's best candidate on those draws (the methods'
// choices, then the on-task candidates of the sample the analytic robust test rates highest)
// and is scored on as many fresh draws: no winner's curse.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/grasp/rules.hpp"
#include "tograsp/objects/category.hpp"
#include "tograsp/robot/select.hpp"
#include "tograsp/robot/simulate.hpp"
#include "tograsp/sim/execution.hpp"

namespace tograsp::eval {

// How a method turns the networks' scores into its choice.
enum class Ranking {
  kTogProduct,  // TOG-T x TOG-S (robot::select_grasps as the robot side runs it)
  kStability,   // TOG-S alone, every candidate task-suitable
  kRandom,      // a random antipodal-looking candidate
  kOracle,      // no choice: the bound over the view's feasible candidates
};
struct Method {
  std::string name;
  Ranking ranking = Ranking::kTogProduct;
  std::string togt;  // the TOG-T folder of the models it reads ("togt-truth": left out without)
  bool fallback = false, gate = false;  // robot::CandidateOptions's
};
// The benchmark's methods, in the tables' order.
inline const std::vector<Method> kMethods = {
    {"ours", Ranking::kTogProduct, "togt"},
    {"ours+fallback", Ranking::kTogProduct, "togt", true},
    {"ours-gated", Ranking::kTogProduct, "togt", false, true},
    {"truth", Ranking::kTogProduct, "togt-truth"},
    {"truth+fallback", Ranking::kTogProduct, "togt-truth", true},
    {"stability", Ranking::kStability, "togt"},
    {"random", Ranking::kRandom, "togt"},
    {"oracle", Ranking::kOracle, ""}};
// A (category, task) is in the headline when the oracle succeeds in at least this share of its
// trials: a task the gripper can do from the views given.
inline constexpr double kFeasibleOracle = 0.6;

struct BenchObject {
  std::string id, category, source;  // source: "procedural", "ycb", "flat, 8 mm handle", …
  geometry::Mesh mesh;               // canonical frame, part labels of the category
  bool flat = false;                 // on the table even if its category lies on a rest
};

// `object` squashed along z (up when it lies flat) until its handle's middle tenth is
// `thickness` m thick, flat on the table, its id and source naming the thickness (bench tog
// --flat-handles). Throws InputError (naming the object) when it has no handle part.
BenchObject flatten_handle(const BenchObject& object, double thickness);

struct Trial {
  std::string object, category, source, task, method;
  int view = 0;
  // The oracle: selected = some feasible candidate, held and on_task = one of them succeeded.
  bool selected = false, held = false, on_task = false;
  std::string outcome;  // the lift trial's, or "no grasp"
  float task_score = 0, stability = 0;
  int executed = 0;  // lift trials run: 1 for a chosen grasp, the oracle's count for it
  geometry::Pose T_object_gripper = geometry::Pose::Identity();  // the grasp executed (success)
  // Robust: executions under the error model, how many held and how many also had both
  // fingers on the task's parts (success). The oracle's are on fresh draws; `robust_selection`
  // is its choice's successes on the methods' draws (at least every method's on the view).
  int robust_trials = 0, robust_held = 0, robust_success = 0, robust_selection = 0;
  int robust_executed = 0;  // lift trials the robust figures cost (the oracle's search included)
  // The robust oracle's grasp (object frame), when it had a candidate.
  geometry::Pose T_robust = geometry::Pose::Identity();
};

// One feasible candidate of a view, for comparing ranking rules offline (bench tog --study).
struct StudyCandidate {
  std::string object, source, category, task;
  int view = 0;
  float task_score = 0, truth_score = -1, stability = 0;  // truth: -1 without togt-truth/
  bool on_task = false, held = false;  // held: lifted only when on the task's parts
  geometry::Pose T_object_gripper = geometry::Pose::Identity();  // the candidate, object frame
};

// A studied view's segmented points and their normals in the true object frame (that of
// StudyCandidate::T_object_gripper), for analyses of what the view shows between the pads.
struct StudyView {
  std::string object, task;
  int view = 0;
  std::vector<Eigen::Vector3d> points, normals;
};

struct ExecutionOptions {
  int views = 8;            // per object and task, each with its own yaw
  double max_yaw_deg = 30;  // placing error: yaw uniform in [-max, max]
  robot::CandidateOptions candidates;
  std::uint64_t seed = 1;
  grasp::Gripper gripper = grasp::Gripper::builtin();  // its TOG-S: Gripper::folder("togs")
  int oracle_sample = 200;  // feasible candidates the oracle draws per view (0: no oracle)
  int trials = 8;           // robust executions per chosen grasp (>= 1)
  sim::ErrorModel errors = sim::ErrorModel::builtin();
  // On-task candidates of the sample, best by sim::robust_antipodal, the robust oracle
  // executes `trials` times each (after the methods' choices) until one always succeeds.
  int oracle_shortlist = 16;
  // Objects of these categories lie on a rest this high (robot::SceneOptions::rest_height),
  // as one sets a knife or spoon down to be picked up by either end; the others stand on the
  // table. The robot side is told so by the tag box's bottom.
  double rest_height = 0.04;
  std::vector<std::string> on_rest = {"knife", "spoon"};
  // Non-null: every view's oracle sample, scored and executed in full, is appended here.
  std::vector<StudyCandidate>* study = nullptr;
  std::vector<StudyView>* study_views = nullptr;  // with `study`: each studied view's points
};

// Runs every object x task x view x method; `models` holds togt/, togs/ (Gripper::folder) and
// optionally togt-truth/. Throws InputError for missing models or an object without part labels.
std::vector<Trial> run_execution(const std::vector<BenchObject>& objects,
                                 const objects::CategoryRegistry& categories,
                                 const grasp::Rules& rules, const std::filesystem::path& models,
                                 const ExecutionOptions& options);

// The robust oracle's search over `candidates` in their order: the first with the most
// successes over `draws` (succeeds(i, d): candidate i under draw d), if above `floor` (the best
// known already; -1 for none), stopping at one that succeeds in every draw. A candidate stops
// once its failures rule it out; a few run in parallel against the best before them, so the
// pick is that of executing every candidate in full, whatever the thread count.
struct RobustPick {
  int index = -1, successes = -1;  // index -1: none above floor
  int executed = 0;                // succeeds() calls made
};
RobustPick robust_pick(int floor, std::size_t candidates, int draws,
                       const std::function<bool(std::size_t, int)>& succeeds);

// One view of the benchmark's scene: `ob` beside the tag (on the rest if its category goes on
// one), turned by a yaw from `rng`, depth noise 1 mm; the object segmented by the tag as the
// robot side does. `seg` is empty when the tag or the object was not found (`failure` says
// which: "no tag", "no object").
struct BenchView {
  robot::SimulatedView sim;
  std::optional<robot::Segmentation> seg;
  std::string failure;
};
BenchView bench_view(const BenchObject& ob, const ExecutionOptions& options, core::Rng& rng);

// Up to `count` of the view's feasible candidates (options.candidates and options.gripper:
// free of the scene and the table, in the approach cone) in a random order, T_object_gripper in
// the true object frame; `any` tells whether there was one at all.
std::vector<robot::RankedGrasp> feasible_sample(const robot::SimulatedView& sim,
                                                const robot::Segmentation& seg,
                                                const ExecutionOptions& options, int count,
                                                core::Rng rng, bool& any);

// TOG-S labels on what the robot side sees (`tograsp stability views`): per view of
// options.views (seeded by options.seed and the object's id), the view's object grid and up to
// `per_view` of its feasible candidates (object frame of the view, as TOG-S scores them), each
// lifted on the true mesh. With `robust` > 0, each is also executed `robust` times under
// options.errors (draws of its own) and rated by sim::robust_antipodal on the same draws.
// Views without a segmentation are left out; per_view 0 gives the views alone (the same grids
// and points). Throws InputError for per_view < 0, robust < 0.
struct ViewLabel {
  grasp::SurfaceGrasp g;
  bool stable = false;
  std::string outcome;               // the lift trial's
  bool antipodal = false;            // sim::antipodal at the chosen pose
  std::array<int, 2> parts{-1, -1};  // the part each finger meets (finger_contacts)
  int trials = 0, held = 0;          // robust executions and how many held
  double analytic = 0;               // sim::robust_antipodal on those draws
};
struct LabelledView {
  int view = 0;
  geometry::VoxelGrid grid;
  std::vector<Eigen::Vector3d> points, normals;  // the visible points, the view's object frame
  std::vector<ViewLabel> labels;
};
std::vector<LabelledView> label_views(const BenchObject& ob, const ExecutionOptions& options,
                                      int per_view, int robust = 0);

// Where each finger of the open gripper at T (object frame), closing towards the TCP, first
// meets `mesh`: the nearest hit along its inner face, fingertip to palm (the -x finger, then
// the +x one). face -1: it meets nothing; part -1: the mesh has no part labels.
struct FingerContact {
  int face = -1, part = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};
std::array<FingerContact, 2> finger_contacts(const geometry::Mesh& mesh, const geometry::Pose& T,
                                             const grasp::Gripper& gripper);

// Success's part test: both fingers' contacts (finger_contacts) on parts `rule` allows; `box`
// is the mesh's bounds.
bool fingers_on_task(const geometry::Mesh& mesh, const geometry::Pose& T,
                     const grasp::PartRule& rule, const grasp::Gripper& gripper,
                     const Eigen::AlignedBox3d& box);

// Wilson score interval (95 %) of k successes in n trials.
std::pair<double, double> wilson(int k, int n);

// The tables of docs/results.md: success per (source, category, task) and method beside the
// oracle, the headline (tasks where the oracle reaches kFeasibleOracle) with 95 % intervals and
// each method's share of the oracle, then per method: trials, grasp chosen, held, fingers on
// the task's parts, success, success when chosen, and its failures split by the oracle into
// "no good candidate" (the oracle failed too) and "not chosen".
std::string execution_markdown(const std::vector<Trial>& trials);

}  // namespace tograsp::eval
