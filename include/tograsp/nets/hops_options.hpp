#pragma once
// The shape and ablation switches of the HOPS network (no LibTorch here).

namespace tograsp::nets {

struct HopsOptions {
  int image_size = 128, crop_size = 64, voxel_size = 50;
  int embedding = 128;
  double fov_deg = 50;  // horizontal field of view of the training camera (positions depend on it)
  bool object_uses_hand = true;  // ablation of Fig. 5: the object predictor without hand input
  bool hand_refinement = true;   // ablation of Fig. 7: no object-informed refinement
  bool hand_as_joints = false;   // ablation of Fig. 8: H-JP (21 joint positions) instead of H-PC
  // p_O = hand anchor + offset, hand inputs and offset in decimetres (the anchor: p_H, or the
  // wrist joint for H-JP). Off: o_p regresses p_O in metres from image features with the hand
  // in metres beside them, which it learns to ignore. Needs object_uses_hand.
  bool object_position_relative = true;
};

}  // namespace tograsp::nets
