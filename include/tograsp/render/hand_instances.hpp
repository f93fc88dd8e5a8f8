#pragma once
// The hand in a render scene as rigid instances: one capsule mesh per collision capsule, built
// once, posed per sample from the forward kinematics (no BVH rebuild when the hand moves).
#include <vector>

#include "tograsp/hand/hand_model.hpp"
#include "tograsp/render/renderer.hpp"

namespace tograsp::render {

struct HandInstances {
  std::vector<int> meshes;     // one capsule mesh per capsule of HandModel::pose
  std::vector<int> instances;  // and its instance
};

// Adds the hand's capsules to `scene` with `label`, all with `appearance`; pose it before
// rendering.
HandInstances add_hand(Scene& scene, const hand::HandModel& model, const Appearance& appearance,
                       int label);

// Places the hand at T_world_hand with joint angles beta (call Scene::commit afterwards).
void pose_hand(Scene& scene, const HandInstances& hand, const hand::HandModel& model,
               const geometry::Pose& T_world_hand, const hand::Beta& beta);

}  // namespace tograsp::render
