#include "tograsp/mine/settle.hpp"

#include <cmath>
#include <limits>

#include "tograsp/core/error.hpp"

namespace tograsp::mine {

namespace {

constexpr double kPadCap = 0.015;    // metres: a pad farther than this counts as this far
constexpr double kDepthStep = 0.01;  // the depth factor's grid
constexpr int kMinPoints = 10;       // points on the mask below which a turn is not judged

}  // namespace

geometry::Pose object_frame(const geometry::Pose& T_camera_object,
                            const geometry::Pose& T_camera_hand) {
  return T_camera_object.inverse() * T_camera_hand;
}

geometry::Pose settle_depth(const hand::HandModel& hand, const hand::Beta& beta,
                            const geometry::Pose& T_camera_hand,
                            const geometry::Pose& T_camera_object,
                            const geometry::DistanceField& field, double range, double* scale,
                            double* cost_out) {
  const auto pads = hand.pose(beta).pads;
  const geometry::Pose T_object_camera = T_camera_object.inverse();
  auto cost = [&](double f) {
    geometry::Pose T = T_camera_hand;
    T.translation() *= f;
    double c = 0;
    for (const auto& pad : pads)
      c += std::min(std::abs(field.distance(T_object_camera * (T * pad.point))), kPadCap);
    return c;
  };
  // Ties (all pads beyond the cap) keep the factor nearest 1.
  double best = 1, best_cost = cost(1);
  const int steps = static_cast<int>(std::round(range / kDepthStep));
  for (int k = -steps; k <= steps; ++k) {
    const double f = 1 + kDepthStep * k, c = cost(f);
    if (c < best_cost - 1e-12 ||
        (std::abs(c - best_cost) <= 1e-12 && std::abs(f - 1) < std::abs(best - 1)))
      best = f, best_cost = c;
  }
  if (scale) *scale = best;
  if (cost_out) *cost_out = best_cost;
  geometry::Pose T = T_camera_hand;
  T.translation() *= best;
  return T;
}

Settled settle_ends(const hand::HandModel& hand, const hand::Beta& beta,
                    const geometry::Pose& T_camera_hand, const geometry::Pose& T_camera_object,
                    const geometry::DistanceField& field, const std::vector<Eigen::Matrix3d>& turns,
                    double range, double margin) {
  Settled best;
  for (std::size_t k = 0; k < turns.size(); ++k) {
    geometry::Pose T_co = T_camera_object;
    T_co.linear() = T_camera_object.linear() * turns[k];
    double scale = 1, cost = 0;
    const geometry::Pose T_ch =
        settle_depth(hand, beta, T_camera_hand, T_co, field, range, &scale, &cost);
    best.costs.push_back(cost);
    if (k == 0 || cost < best.costs[best.turn] - margin) {
      best.T_camera_object = T_co, best.T_camera_hand = T_ch;
      best.scale = scale, best.turn = static_cast<int>(k);
    }
  }
  return best;
}

std::vector<double> end_agreement(const std::vector<Eigen::Vector3d>& surface, int main_axis,
                                  const geometry::Pose& T_camera_object,
                                  const std::vector<Eigen::Matrix3d>& turns,
                                  const render::Camera& camera, const cv::Mat& object_mask,
                                  const cv::Mat& tip) {
  if (object_mask.size() != tip.size() || object_mask.type() != CV_8U || tip.type() != CV_32F)
    throw core::InputError("end_agreement", "object_mask, tip",
                           "a CV_8U mask and a CV_32F map of one size");
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& q : surface) lo = std::min(lo, q[main_axis]), hi = std::max(hi, q[main_axis]);
  const double mid = (lo + hi) / 2;
  std::vector<double> out;
  for (const auto& turn : turns) {
    geometry::Pose T = T_camera_object;
    T.linear() = T_camera_object.linear() * turn;
    double sum = 0;
    int n = 0;
    for (const auto& q : surface) {
      const Eigen::Vector2d uv = camera.project(T * q);
      if (!uv.allFinite() || uv.x() < 0 || uv.y() < 0 || uv.x() >= tip.cols || uv.y() >= tip.rows)
        continue;
      const int u = static_cast<int>(uv.x()), v = static_cast<int>(uv.y());
      if (!object_mask.at<uchar>(v, u)) continue;
      const double t = tip.at<float>(v, u);
      sum += q[main_axis] > mid ? t : 1 - t;
      ++n;
    }
    out.push_back(n >= kMinPoints ? sum / n : std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

}  // namespace tograsp::mine
