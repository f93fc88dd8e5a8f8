// The MediaPipe Hands pipeline: anchors, palm decoding and suppression, the hand region on
// hand-made numbers; the whole detector on the real photos of ../shared/data (skipped without
// them or without the models of scripts/install-deps.sh).
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/hands/detect.hpp"
#include "tograsp/hands/fit.hpp"
#include "tograsp/hands/object.hpp"

using namespace tograsp;
using hands::Palm;

namespace {

constexpr double kEps = 1e-9;

// Raw detector outputs with every score far below threshold, and `set` to place detections.
struct Raw {
  std::vector<float> boxes = std::vector<float>(2016 * 18, 0.f);
  std::vector<float> scores = std::vector<float>(2016, -50.f);
  // A detection at anchor `a`: centre offset (dx, dy) and size (w, h) in input pixels, keypoints
  // all at the centre, raw score `s`.
  void set(int a, float dx, float dy, float w, float h, float s) {
    float* v = boxes.data() + a * 18;
    v[0] = dx, v[1] = dy, v[2] = w, v[3] = h;
    for (int k = 0; k < 7; ++k) v[4 + 2 * k] = dx, v[5 + 2 * k] = dy;
    scores[a] = s;
  }
};

std::filesystem::path mediapipe_dir() {
  return std::filesystem::path(TOGRASP_MODELS_DIR) / "mediapipe";
}

}  // namespace

TEST(PalmAnchors, TwoGridsOf2016Centres) {
  const auto a = hands::palm_anchors();
  ASSERT_EQ(a.size(), 2016u);
  EXPECT_NEAR(a[0].x(), 0.5 / 24, kEps);  // stride 8: 24 x 24 cells, two anchors each
  EXPECT_NEAR(a[1].x(), 0.5 / 24, kEps);
  EXPECT_NEAR(a[2].x(), 1.5 / 24, kEps);
  EXPECT_NEAR(a[48].y(), 1.5 / 24, kEps);
  EXPECT_NEAR(a[1152].x(), 0.5 / 12, kEps);  // stride 16: 12 x 12 cells, six anchors each
  EXPECT_NEAR(a[1158].x(), 1.5 / 12, kEps);
  EXPECT_NEAR(a[2015].x(), 11.5 / 12, kEps);
  EXPECT_NEAR(a[2015].y(), 11.5 / 12, kEps);
}

// Two overlapping palms merge into their score-weighted mean (the best one's score kept); a
// distant one stays; one below the threshold is dropped.
TEST(DecodePalms, WeightedSuppression) {
  Raw r;
  r.set(0, 0, 0, 40, 40, 2.f);      // sigmoid 0.881 at anchor (4, 4) px
  r.set(1, 9.6f, 0, 40, 40, 0.f);   // sigmoid 0.5: same anchor, 9.6 px to the right, IoU 0.61
  r.set(2015, 0, 0, 20, 20, 1.f);   // far corner
  r.set(1000, 0, 0, 30, 30, -1.f);  // sigmoid 0.27: below 0.5
  const auto palms = hands::decode_palms(r.boxes, r.scores, 0.5);
  ASSERT_EQ(palms.size(), 2u);
  const double s0 = 1 / (1 + std::exp(-2.0)), s1 = 0.5;
  EXPECT_NEAR(palms[0].score, s0, 1e-6);
  const double x0 = 0.5 / 24, x1 = 0.5 / 24 + 9.6 / 192;
  EXPECT_NEAR(palms[0].center.x(), (s0 * x0 + s1 * x1) / (s0 + s1), 1e-6);
  EXPECT_NEAR(palms[0].size.x(), 40.0 / 192, 1e-6);
  EXPECT_NEAR(palms[0].keypoints[3].x(), palms[0].center.x(), 1e-6);
  EXPECT_NEAR(palms[1].center.x(), 11.5 / 12, 1e-6);
  EXPECT_NEAR(palms[1].size.y(), 20.0 / 192, 1e-6);
  TOGRASP_EXPECT_THROW_MSG(hands::decode_palms({1, 2}, r.scores, 0.5), core::InputError,
                           "2016 x 18 box values");
}

// Upright (wrist below the knuckle): no rotation, the centre moved up half the palm's height,
// the side 2.6 times the palm's longer one. Pointing right: a quarter turn, moved right.
TEST(HandRect, RotatedShiftedAndEnlargedAsMediaPipe) {
  Palm p;
  p.center = {0.5, 0.5};
  p.size = {0.2, 0.1};  // 40 x 10 px in a 200 x 100 image
  p.keypoints[0] = {0.5, 0.6};
  p.keypoints[2] = {0.5, 0.4};
  auto r = hands::hand_rect(p, 200, 100);
  EXPECT_NEAR(r.rotation, 0, kEps);
  EXPECT_NEAR(r.center.x(), 0.5, kEps);
  EXPECT_NEAR(r.center.y(), 0.45, kEps);
  EXPECT_NEAR(r.size.x(), 40 * 2.6 / 200, kEps);
  EXPECT_NEAR(r.size.y(), 40 * 2.6 / 100, kEps);
  p.keypoints[0] = {0.4, 0.5};
  p.keypoints[2] = {0.6, 0.5};
  r = hands::hand_rect(p, 200, 100);
  EXPECT_NEAR(r.rotation, M_PI / 2, kEps);
  EXPECT_NEAR(r.center.x(), 0.5 + 0.5 * 10 / 200, kEps);  // half the 10 px height, along +x
  EXPECT_NEAR(r.center.y(), 0.5, kEps);
}

// The real photos: a hand in at least 9 of the 10 (the target), each with its landmarks on the
// palm the detector found (wrist landmark within a palm size of the palm's wrist keypoint),
// which checks the crop and its mapping back; a blank image gives no hand.
TEST(Detector, FindsTheHandsOfTheRealPhotos) {
  TOGRASP_REQUIRE_DATA(dir, "photos-ho3d");
  if (!std::filesystem::exists(mediapipe_dir() / "VERSION"))
    GTEST_SKIP() << mediapipe_dir() << " absent (scripts/install-deps.sh)";
  const hands::Detector detector(mediapipe_dir());
  int found = 0, photos = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".png") continue;
    ++photos;
    const cv::Mat bgr = cv::imread(e.path().string());
    const auto hs = detector.detect(bgr);
    if (hs.empty()) continue;
    ++found;
    const auto& h = hs[0];
    EXPECT_GE(h.presence, 0.5) << e.path();
    const Eigen::Vector2d px(bgr.cols, bgr.rows);
    const Eigen::Vector2d wrist = h.palm.keypoints[0].cwiseProduct(px);
    const double palm_px = h.palm.size.cwiseProduct(px).maxCoeff();
    EXPECT_LT((h.landmarks[0].head<2>() - wrist).norm(), palm_px) << e.path();
    for (const auto& l : h.landmarks) {
      EXPECT_GT(l.x(), -0.25 * bgr.cols) << e.path();
      EXPECT_LT(l.x(), 1.25 * bgr.cols) << e.path();
    }
    // World landmarks are metric: a wrist-to-middle-knuckle length of an adult hand.
    const double palm_m = (h.world[9] - h.world[0]).norm();
    EXPECT_GT(palm_m, 0.05) << e.path();
    EXPECT_LT(palm_m, 0.13) << e.path();
    // The held object's mask does not depend on what the thread did before: GrabCut's k-means
    // draws from the thread's cv::theRNG().
    const cv::Mat mask = hands::held_object_mask(bgr, h);
    for (int k = 0; k < 5; ++k) cv::theRNG().next();
    const cv::Mat again = hands::held_object_mask(bgr, h);
    ASSERT_EQ(mask.empty(), again.empty()) << e.path();
    if (!mask.empty()) {
      EXPECT_EQ(cv::countNonZero(mask != again), 0) << e.path();
    }
  }
  EXPECT_EQ(photos, 10);
  EXPECT_GE(found, 9);
  EXPECT_TRUE(detector.detect(cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(255))).empty());
  TOGRASP_EXPECT_THROW_MSG(detector.detect(cv::Mat()), core::InputError, "8-bit BGR image");
}

// Landmarks made from a posed hand of ours (2-D by projection, 3-D about their centroid, as
// MediaPipe gives them): the fit finds its position, keypoints and joints again; the mirror
// image of the same hand, called a left hand, is fitted as that mirror.
TEST(FitHand, RecoversAPosedHandFromItsLandmarks) {
  const hand::HandModel model;
  render::Camera cam;
  cam.fx = cam.fy = 600, cam.cx = 320, cam.cy = 240, cam.width = 640, cam.height = 480;
  hand::Beta beta = hand::Beta::Constant(0.35);
  beta(2) = 0.2;  // thumb rotation: a value the keypoints pin down
  const geometry::Pose T =
      geometry::make_pose(geometry::rotation_from_euler(Eigen::Vector3d(0.4, -0.3, 1.2)),
                          Eigen::Vector3d(0.04, -0.03, 0.5));
  const hand::Keypoints kp = hand::posed_keypoints(model, T, beta);
  for (const bool right : {true, false}) {
    const Eigen::Vector3d flip(right ? 1 : -1, 1, 1);
    hands::Hand h;
    h.right = right;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : kp) centroid += p.cwiseProduct(flip) / 21;
    for (int k = 0; k < 21; ++k) {
      const Eigen::Vector3d p = kp[hands::kFhbOfLandmark[k]].cwiseProduct(flip);
      h.landmarks[k] =
          Eigen::Vector3d(cam.fx * p.x() / p.z() + cam.cx, cam.fy * p.y() / p.z() + cam.cy, 0);
      h.world[k] = 0.8 * (p - centroid);  // MediaPipe's palm smaller than ours
    }
    const hands::HandFit fit = hands::fit_hand(model, h, cam);
    EXPECT_EQ(fit.mirrored, !right);
    EXPECT_LT(fit.keypoint_error_m, 1e-3);
    EXPECT_LT(fit.reprojection_px, 1.0);
    EXPECT_LT((fit.T_camera_hand.translation() - T.translation()).norm(), 2e-3);
    EXPECT_NEAR(fit.landmark_scale, 1 / 0.8, 1e-9);
    EXPECT_LT((fit.beta - beta).cwiseAbs().mean() * 180 / M_PI, 3.0);
  }
  render::Camera none;
  TOGRASP_EXPECT_THROW_MSG(hands::fit_hand(model, hands::Hand{}, none), core::InputError,
                           "positive focal lengths");
}

// A hand drawn from landmarks closing from the left on a red disc over a grey, noisy
// background: the hand's mask covers its landmarks and not the disc; the held object's mask
// is the disc.
TEST(HeldObject, GrowsTheObjectTheFingersCloseOn) {
  cv::Mat img(200, 200, CV_8UC3);
  cv::randn(img, cv::Scalar::all(128), cv::Scalar::all(12));
  const cv::Point centre(125, 100);
  cv::circle(img, centre, 30, cv::Scalar(30, 30, 200), cv::FILLED);
  hands::Hand h;
  h.landmarks[0] = {40, 100, 0};  // wrist
  // Thumb above, four fingers below: knuckles near x = 75, tips on the disc's edge.
  const double knuckle_y[4] = {86, 96, 106, 116};
  h.landmarks[1] = {55, 85, 0}, h.landmarks[2] = {68, 76, 0}, h.landmarks[3] = {82, 72, 0};
  h.landmarks[4] = {96, 75, 0};
  for (int f = 0; f < 4; ++f) {
    const int base = 5 + 4 * f;
    for (int j = 0; j < 4; ++j) h.landmarks[base + j] = {75.0 + 6 * j, knuckle_y[f] + 3 * j, 0};
  }
  for (int k = 0; k < 21; ++k) h.world[k].setZero();
  // The hand's region as MediaPipe's rectangle would give it: around hand and disc.
  h.crop.center = {0.45, 0.5};
  h.crop.size = {0.7, 0.7};
  h.crop.rotation = M_PI / 2;
  const cv::Mat hand = hands::hand_mask(h, img.size());
  for (const auto& l : h.landmarks) EXPECT_GT(hand.at<uint8_t>(cv::Point(l.x(), l.y())), 0);
  EXPECT_EQ(hand.at<uint8_t>(centre), 0);
  const cv::Mat object = hands::held_object_mask(img, h);
  ASSERT_FALSE(object.empty());
  cv::Mat truth = cv::Mat::zeros(img.size(), CV_8U);
  cv::circle(truth, centre, 30, cv::Scalar(255), cv::FILLED);
  const double iou =
      cv::countNonZero(object & truth) / static_cast<double>(cv::countNonZero(object | truth));
  EXPECT_GT(iou, 0.7);
  TOGRASP_EXPECT_THROW_MSG(hands::held_object_mask(cv::Mat(), h), core::InputError, "8-bit BGR");
}
