#pragma once
// The First-Person Hand Action Benchmark (Garcia-Hernando et al., CVPR 2018) as hand training
// data, as the paper trains its hand predictor (Sec. IV-A). Layout read:
//   <root>/Hand_pose_annotation_v1/<subject>/<action>/<sequence>/skeleton.txt
//       one line per frame: "t x1 y1 z1 ... x21 y21 z21", millimetres, world frame, joints in
//       FHB order (wrist, the five MCPs, then PIP, DIP, TIP of each finger: our order)
//   <root>/Video_files/<subject>/<action>/<sequence>/color/color_<tttt>.jpeg
// Keypoints go to the colour camera by the dataset's extrinsics, then to theta_H and beta by
// the hand IK; X is the frame padded to a square, X_H^c the crop around the projected hand.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "tograsp/hand/hand_model.hpp"

namespace tograsp::dataset {

struct FhbCamera {
  // The published colour intrinsics (pixels of the 1920 x 1080 frames) and world -> colour
  // camera extrinsics (millimetres).
  double fx = 1395.749023, fy = 1395.749268, cx = 935.732544, cy = 540.681030;
  Eigen::Matrix4d T_camera_world =
      (Eigen::Matrix4d() << 0.999988496304, -0.00468848412856, 0.000982563360594, 25.7,
       0.00469115935266, 0.999985218048, -0.00273845880292, 1.22, -0.000969709653873,
       0.00274303671904, 0.99999576807, 3.902, 0, 0, 0, 1)
          .finished();
};

struct FhbFrame {
  std::string subject, action, sequence;
  int frame = 0;
  std::filesystem::path color;  // the colour image
  hand::Keypoints keypoints;    // colour camera frame, metres
};

// Every annotated frame under `root`, in path order. Throws InputError naming the file and
// line for a line that is not a frame number and 63 finite numbers, or when no skeleton.txt
// is found.
std::vector<FhbFrame> read_fhb(const std::filesystem::path& root, const FhbCamera& camera = {});

struct FhbConvertOptions {
  int image_size = 128, crop_size = 64;
  int max_frames = 0;  // 0: all
  int frame_step = 1;  // every n-th frame of each sequence (neighbours are near-duplicates)
  int shard_size = 256;
};

struct FhbConvertStats {
  int frames = 0, written = 0, missing_images = 0;
  double mean_ik_error_mm = 0;
};

// Writes a hand-only HOPS dataset (docs/formats.md: samples without an object, category "")
// from the frames of `root` to `out`: IK labels, X and X_H^c, split by sequence. Frames whose
// colour image is missing are counted, not written. Throws InputError for a bad layout or an
// existing `out`.
FhbConvertStats convert_fhb(const std::filesystem::path& root, const std::filesystem::path& out,
                            const hand::HandModel& hand, const FhbConvertOptions& options = {},
                            const FhbCamera& camera = {});

}  // namespace tograsp::dataset
