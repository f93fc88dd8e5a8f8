#pragma once
// Stability labels of parallel-jaw grasps (TOG-S training data, paper Sec. III-B): a MuJoCo 2.2
// trial and an analytic antipodal test to compare with (docs/stability.md).
//
// The MuJoCo trial, in the object frame with the object floating still: the gripper (palm and
// two fingers with capsule pads, configs/gripper.yaml) stands at T_object_gripper, open; it
// closes with its force limit, gravity comes on, it lifts 10 cm in 1 s, shakes +-2 cm at 4 Hz
// for 0.5 s along its own y axis and holds for 0.3 s. The grasp is stable when the object
// ends within 2 cm and 15 degrees of where it sat in the gripper after closing.
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tograsp/core/rng.hpp"

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/grasp/gripper.hpp"

namespace tograsp::sim {

struct LiftOptions {
  double dt = 0.002;                         // s
  double close_time = 0.4, lift_time = 1.0;  // s
  double lift = 0.10;                        // m
  double shake_amplitude = 0.02, shake_hz = 4, shake_time = 0.5, hold_time = 0.3;
  double friction = 1.0;                       // sliding, between pads and object
  double density = 500;                        // kg/m^3 of the object (its convex pieces)
  double max_shift = 0.02, max_turn_deg = 15;  // tolerances of "stayed in the hand"
};

struct LiftResult {
  bool stable = false;
  // "held", "collision" (the open gripper already cuts into the object), "empty" (the fingers
  // closed on nothing), "dropped", "slipped" or "diverged" (the simulation blew up: unstable).
  std::string outcome;
  double shift = 0, turn_deg = 0;  // of the object in the gripper, end against after closing
};

class LiftTrial {
 public:
  // The object collides as its convex pieces: one per labelled part (each part's hull), or the
  // whole mesh's hull when unlabelled. Throws InputError for an invalid mesh.
  LiftTrial(const geometry::Mesh& mesh, const grasp::Gripper& gripper,
            const LiftOptions& options = {});
  ~LiftTrial();
  LiftTrial(const LiftTrial&) = delete;
  LiftTrial& operator=(const LiftTrial&) = delete;

  // One trial with LiftOptions::friction; deterministic. Throws IoError if MuJoCo refuses the
  // model it is given.
  LiftResult run(const geometry::Pose& T_object_gripper) const;
  // The same with the pads' sliding friction `friction` instead.
  LiftResult run(const geometry::Pose& T_object_gripper, double friction) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct AntipodalResult {
  bool stable = false;
  double width = 0;     // between the two contacts, m
  std::string outcome;  // "antipodal", "outside cones", "missed"
};

// The analytic label: a closing line along the gripper's x axis, at one of five depths across
// the pads, meets the surface at two contacts within the opening whose normals both lie within
// the friction cone (half-angle atan(friction)) of the line. No collision test: the palm and
// the fingers' backs may still hit the object, which the MuJoCo trial sees.
AntipodalResult antipodal(const geometry::Mesh& mesh, const geometry::Pose& T_object_gripper,
                          const grasp::Gripper& gripper, double friction = 0.5);

struct StabilityLabel {
  grasp::SurfaceGrasp grasp;
  geometry::Pose T_object_gripper;
  LiftResult lift;
  AntipodalResult analytic;
  // Share of the trials held: this one and CandidateOptions::repeats more with the gripper
  // moved a little (none without repeats). A label that does not hang on a tenth of a millimetre.
  std::optional<double> held_share;
};

struct CandidateOptions {
  // The robot side's candidates (grasp::kCandidateOffsets, kCandidateRolls over half a turn),
  // each roll also turned by pi: TOG-S is asked about both.
  std::vector<double> offsets = grasp::kCandidateOffsets;  // s of the TCP, metres (inside: < 0)
  int rolls = grasp::kCandidateRolls;
  double friction = 0.5;  // of the analytic label's cones
  // Lift trials more per candidate, the gripper moved by a normal offset of `jitter` (m) per
  // axis, drawn from a stream of the candidate's own: the candidates do not change with them.
  int repeats = 0;
  double jitter = 0.0005;
};

// `count` candidate grasps on `mesh`: points drawn uniformly on the surface with their face
// normals, each with a roll and an offset drawn from the candidates' (the roll turned by pi
// half the time); each labelled by the MuJoCo trial and the analytic test. Deterministic for a
// given rng state. Throws InputError for empty offsets, rolls < 1, repeats < 0 or a jitter that
// is not positive.
std::vector<StabilityLabel> label_candidates(const geometry::Mesh& mesh,
                                             const grasp::Gripper& gripper, int count,
                                             core::Rng& rng, const LiftOptions& lift = {},
                                             const CandidateOptions& candidates = {});

// The labels `tograsp --seed <seed> stability label` makes for the library object `name`
// ("<category>/<id>"): label_candidates on a stream of its own. Throws as label_candidates.
std::vector<StabilityLabel> label_object(const geometry::Mesh& mesh, const grasp::Gripper& gripper,
                                         int count, std::uint64_t seed, const std::string& name,
                                         const CandidateOptions& candidates = {});

nlohmann::json to_json(const StabilityLabel& label);

}  // namespace tograsp::sim
