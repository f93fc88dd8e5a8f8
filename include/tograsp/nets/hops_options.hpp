#pragma once
// The shape and ablation switches of the HOPS network (no LibTorch here).

namespace tograsp::nets {

// How the mesh is chosen among the candidates from their match logits l: with temperature T > 0
// the one of the highest expected voxel F1 under the posterior softmax(l / T) (F1 against every
// candidate, precomputed), so that an unsure match falls back on a typical shape; T = 0 the
// highest logit (the paper's nearest neighbour). docs/hops.md measures T on the val split.
inline constexpr double kRetrievalTemperature = 1.0;

struct HopsOptions {
  int image_size = 128, crop_size = 64, voxel_size = 50;
  int embedding = 128;
  double fov_deg = 50;  // horizontal field of view of the training camera (positions depend on it)
  bool object_uses_hand = true;  // ablation of Fig. 5: the object predictor without hand input
  bool hand_refinement = true;   // ablation of Fig. 7: no object-informed refinement
  bool hand_as_joints = false;   // ablation of Fig. 8: H-JP (21 joint positions) instead of H-PC
  // Positions as the image tells them: where along the image (the ray's slopes) and a log
  // depth, back-projected through the training camera (back_project). Off: camera-frame metres.
  bool image_positions = true;
  // The object's position anchored to the hand's (the anchor: p_H, or the wrist joint for
  // H-JP), hand inputs in decimetres: with image_positions, the object's depth is the anchor's
  // times exp(o_p's d), its ray from the image (a hand, of known size, tells depth better than an
  // object of any size); without, p_O = anchor + o_p's offset (dm). Off: o_p regresses the
  // position alone, with the hand in metres beside the image features, which it learns to
  // ignore. Needs object_uses_hand.
  bool object_position_relative = true;
  // The crops' boxes (dataset::crop_box_features) beside the image features of every position
  // head: the crops are resized to one size and X is 128 px, so the hand's apparent size, which
  // tells its depth, is otherwise read from a few pixels of X. Off: the paper's inputs only.
  bool crop_boxes = true;
  // o_p also given the hand's orientation W_H (H-PC only; a checkpoint records whether it was
  // on): a held object's offset from the hand varies less in the hand's frame than in
  // the camera's. Off: o_p gets p_H alone, as in the paper.
  bool position_hand_rotation = true;
  // h_p and h'_p also given X_H^c's features (a checkpoint records whether it was on): a hand's
  // size in the image tells its depth only with its pose (a fist looks smaller than an open
  // hand), which the crop shows. Off: they read X (and the boxes) only, as in the paper.
  bool hand_position_crop = true;
};

}  // namespace tograsp::nets
