#pragma once
// Placing a mined hand on its object: the hand pose in the object frame, its depth along the
// viewing ray and the object's ends settled by the contact between the hand and the retrieved
// mesh, or by the image's tip probabilities (paper Sec. III-B; docs/mining.md).
#include <opencv2/core.hpp>
#include <vector>

#include "tograsp/geometry/distance_field.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/hand/hand_model.hpp"
#include "tograsp/render/renderer.hpp"

namespace tograsp::mine {

// How far (a fraction of the predicted depth) settle_depth looks either way by default.
inline constexpr double kDepthRange = 0.3;
// Metres a turn of the object's ends must lower the contact cost by to replace the prediction.
inline constexpr double kEndMargin = 0.002;

// The hand pose in the object frame from camera-frame poses: T_camera_object^-1 T_camera_hand.
geometry::Pose object_frame(const geometry::Pose& T_camera_object,
                            const geometry::Pose& T_camera_hand);

// The hand moved along its viewing ray (its pixel kept, depth times a factor in
// [1 - range, 1 + range]) to where its virtual contacts lie nearest the object's surface: the
// sum over pads of min(|signed distance|, 15 mm), minimised on a 1 % grid. Depth is what an
// image tells least; a holding hand touches the object. `field`: the mesh's, object frame.
// `scale` receives the factor, `cost` the minimised sum (metres). Returns the new T_camera_hand.
geometry::Pose settle_depth(const hand::HandModel& hand, const hand::Beta& beta,
                            const geometry::Pose& T_camera_hand,
                            const geometry::Pose& T_camera_object,
                            const geometry::DistanceField& field, double range = kDepthRange,
                            double* scale = nullptr, double* cost = nullptr);

struct Settled {
  geometry::Pose T_camera_object, T_camera_hand;
  double scale = 1;
  int turn = 0;               // index into the turns (0: the orientation as predicted)
  std::vector<double> costs;  // the contact cost of each turn (metres)
};
// The object's orientation among `turns` (object-frame rotations, the identity first:
// geometry::end_turns, or the identity alone to keep the prediction) whose settled hand
// (settle_depth over `range`) touches the mesh best; a turn must lower the contact cost by more
// than `margin` metres to replace the prediction. An image rarely tells a thin object's ends
// apart; the shape of a holding hand does.
Settled settle_ends(const hand::HandModel& hand, const hand::Beta& beta,
                    const geometry::Pose& T_camera_hand, const geometry::Pose& T_camera_object,
                    const geometry::DistanceField& field, const std::vector<Eigen::Matrix3d>& turns,
                    double range, double margin = kEndMargin);

// How well each of `turns` (object-frame rotations, as for settle_ends) puts the object's ends
// where the image sees them: over the `surface` points (object frame) that project (`camera`,
// the image's) onto `object_mask` (CV_8U, non-zero inside), the mean of `tip` (CV_32F, the
// probability of the tip half, Detection::tip) for points on the far half of `main_axis` (beyond
// the points' mid-extent) and of 1 - tip for the others. NaN for a turn that puts fewer than 10
// points on the mask. Throws InputError for masks of another size than tip.
std::vector<double> end_agreement(const std::vector<Eigen::Vector3d>& surface, int main_axis,
                                  const geometry::Pose& T_camera_object,
                                  const std::vector<Eigen::Matrix3d>& turns,
                                  const render::Camera& camera, const cv::Mat& object_mask,
                                  const cv::Mat& tip);

}  // namespace tograsp::mine
