#pragma once
// Executing a grasp as a calibrated robot does (configs/execution.yaml, docs/results.md): the
// gripper lands off the chosen pose by a small error and meets the object with a friction
// from a range, and a grasp is judged by how often it holds over draws of that error, not by
// one trial at exactly the pose chosen (Dex-Net 2.0's robust quality, here with MuJoCo trials).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "tograsp/core/config.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/sim/stability.hpp"

namespace tograsp::sim {

struct ErrorModel {
  double translation_sd = 0.002;  // m, normal per axis of the gripper frame
  double rotation_sd_deg = 2.0;   // normal per axis of the gripper frame, about the TCP
  double friction_min = 0.6, friction_max = 1.0;  // uniform, pads on the object

  static ErrorModel from_config(const core::Config& config);  // throws InputError by field
  static ErrorModel builtin();                                // configs/execution.yaml
  // An execution YAML, or the builtin for an empty path. Throws InputError (naming the file
  // and field) for a missing file, negative spreads or a friction range outside (0, 10].
  static ErrorModel load(const std::filesystem::path& file);
  nlohmann::json to_json() const;
};

// One execution's error: T_executed = T_chosen * delta (delta in the gripper frame).
struct Perturbation {
  geometry::Pose delta = geometry::Pose::Identity();
  double friction = 1.0;
};

// `count` draws of the model from `rng`: the same rng state gives the same draws.
std::vector<Perturbation> draw_perturbations(const ErrorModel& model, int count, core::Rng& rng);

// The pose executed for `chosen` (object frame) under `p`.
geometry::Pose perturbed(const geometry::Pose& chosen, const Perturbation& p);

// `trial` run at `chosen` under each of `perturbations`: whether each held (1) or not (0), in
// their order. Trials run in parallel; the result does not depend on the thread count.
std::vector<char> robust_lift(const LiftTrial& trial, const geometry::Pose& chosen,
                              const std::vector<Perturbation>& perturbations);

// The analytic counterpart (Dex-Net's robust quality with the antipodal test of antipodal()):
// the share of `perturbations` under which `chosen` is antipodal with the drawn friction scaled
// by `cone_scale` (the single test's mu = 0.5 against the trial's 1.0). No collision test.
double robust_antipodal(const geometry::Mesh& mesh, const geometry::Pose& chosen,
                        const grasp::Gripper& gripper,
                        const std::vector<Perturbation>& perturbations, double cone_scale = 0.5);

}  // namespace tograsp::sim
