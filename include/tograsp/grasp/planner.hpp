#pragma once
// Human grasp synthesis in the manner of GraspIt!'s EigenGrasp planner: simulated annealing over
// the wrist pose and the eigengrasp amplitudes, minimising a contact energy over the hand's
// virtual contacts plus penetration and part-rule penalties; then the fingers close until they
// touch, and a grasp is kept if it penetrates at most 2 mm, has at least 3 contacts, is in
// force closure, obeys the part rule and differs from the grasps kept before (docs/grasps.md).
#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/distance_field.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/grasp/eigengrasp.hpp"
#include "tograsp/grasp/quality.hpp"
#include "tograsp/grasp/rules.hpp"
#include "tograsp/hand/hand_model.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::grasp {

struct PlannerOptions {
  int per_object = 20;                     // grasps to keep
  int max_attempts = 400;                  // annealing runs at most
  int steps = 2500;                        // annealing steps per run
  double t0 = 1e6, cooling = 7, dims = 8;  // GraspIt: T = t0 * exp(-cooling * k^(1/dims))
  double max_penetration = 0.002;          // m
  double contact_distance = 0.002;         // m: a link this close to the surface touches it
  int min_contacts = 3;
  double min_wrist_distance = 0.015;         // m: kept grasps differ by this much ...
  double min_wrist_angle = 20 * M_PI / 180;  // ... or this rotation
  double mu = 0.5;
  int cone_edges = 8;
};

struct HumanGrasp {
  geometry::Pose T_object_hand;
  hand::Beta beta;
  std::vector<Contact> contacts;
  double epsilon = 0, volume = 0, energy = 0, penetration = 0;
  int attempt = 0;  // which annealing run found it
};

struct PlanStats {
  int attempts = 0, accepted = 0;
  int few_contacts = 0, penetrating = 0, no_closure = 0, rule = 0, similar = 0;
};

class GraspPlanner {
 public:
  // `object` in its canonical frame with part labels (required unless the rule allows every
  // part). Throws InputError naming `object_id` for an unlabelled object under a part rule or
  // an object with no surface the rule allows.
  GraspPlanner(const geometry::Mesh& object, const std::string& object_id,
               const objects::Category& category, const PartRule& rule, const hand::HandModel& hand,
               const EigenGrasps& eigengrasps, const PlannerOptions& options);
  ~GraspPlanner();

  std::vector<HumanGrasp> plan(core::Rng& rng, PlanStats* stats = nullptr) const;

  // The links touching the object for a hand pose, and the deepest penetration (m).
  std::vector<Contact> contacts(const geometry::Pose& T_object_hand, const hand::Beta& beta,
                                double* penetration) const;
  // Whether the contacts and the palm direction obey the part rule.
  bool obeys_rule(const geometry::Pose& T_object_hand, const std::vector<Contact>& contacts) const;
  Quality quality(const std::vector<Contact>& contacts) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One JSON object per grasp (docs/formats.md): pose rows, beta (rad), contacts with link and
// part names, quality, energy.
nlohmann::json grasp_to_json(const HumanGrasp& g, const objects::Category& category);
// Throws InputError naming `where` for a malformed record.
HumanGrasp grasp_from_json(const nlohmann::json& j, const objects::Category& category,
                           const std::string& where);

// The grasp files under a `grasps plan` folder (<category>/<id>.jsonl), sorted, temporary
// files skipped. Throws InputError if `dir` is not a directory.
std::vector<std::filesystem::path> grasp_files(const std::filesystem::path& dir);

// All grasps of a `grasps plan` file (<category>/<id>.jsonl); `rule` receives their rule.
// Throws InputError naming the file and line of a malformed record.
std::vector<HumanGrasp> read_grasps(const std::filesystem::path& file,
                                    const objects::Category& category, std::string* rule = nullptr);

}  // namespace tograsp::grasp
