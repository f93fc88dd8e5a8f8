// The pictures of a mining run: one overlay per chosen image and their contact sheet.
#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "miner.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/render/overlay.hpp"

namespace tograsp::mine {

namespace fs = std::filesystem;

namespace {

constexpr double kOverlaySide = 480;  // pixels: small images are enlarged to this
constexpr int kSheetTiles = 16, kSheetColumns = 4, kTileSide = 240;

}  // namespace

void draw_overlay(const MineOptions& o, const dataset::ActivityImage& a, const cv::Mat& image,
                  const Detection& d, const dataset::MinedRecord& rec, const geometry::Mesh* mesh,
                  const hand::HandModel& hand) {
  cv::Mat out =
      image.empty() ? cv::Mat(240, 320, CV_8UC3, cv::Scalar(255, 255, 255)) : image.clone();
  const double scale = std::max(1.0, kOverlaySide / std::max(out.cols, out.rows));
  cv::resize(out, out, cv::Size(), scale, scale, cv::INTER_LINEAR);
  for (const auto& [mask, colour] : {std::pair{d.hand_mask, cv::Scalar(0, 140, 255)},
                                     std::pair{d.object_mask, cv::Scalar(255, 90, 0)}}) {
    if (mask.empty()) continue;
    cv::Mat big;
    cv::resize(mask, big, out.size(), 0, 0, cv::INTER_NEAREST);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(big, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(out, contours, -1, colour, 2, cv::LINE_AA);
  }
  if (rec.T_object_hand && mesh && !image.empty()) {
    const auto camera = render::Camera::with_fov(image.cols, image.rows, o.fov_deg * M_PI / 180);
    const geometry::Pose& T_co = *rec.T_camera_object;
    const geometry::Pose T_ch = T_co * *rec.T_object_hand;
    render::draw_silhouette(out, camera, *mesh, T_co, cv::Scalar(255, 120, 0), scale);
    render::draw_axes(out, camera, T_co, 0.05, scale);
    std::array<Eigen::Vector2d, hand::kKeypoints> uv;
    const auto k = hand::posed_keypoints(hand, T_ch, *rec.beta);
    for (int j = 0; j < hand::kKeypoints; ++j) uv[j] = camera.project(k[j]);
    render::draw_hand(out, uv, cv::Scalar(0, 255, 255), scale);
  }
  const std::string label = rec.mined ? fmt::format("{} {}: {} p={:.2f}", rec.category, a.task,
                                                    rec.mesh_id, rec.probability.value_or(0))
                                      : a.task + ": " + rec.reason;
  cv::rectangle(out, cv::Rect(0, 0, out.cols, 24), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::putText(out, label, {6, 17}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
  core::write_png(o.out / "overlays" / fmt::format("{:06d}.png", a.line), out);
}

std::string overlay_sheet(const fs::path& out) {
  if (!fs::is_directory(out / "overlays")) return "";
  std::vector<fs::path> files;  // in label order
  for (const auto& f : fs::directory_iterator(out / "overlays"))
    if (f.path().extension() == ".png") files.push_back(f.path());
  std::sort(files.begin(), files.end());
  std::vector<cv::Mat> tiles;
  for (std::size_t i = 0; i < files.size() && tiles.size() < kSheetTiles; ++i) {
    cv::Mat m = cv::imread(files[i].string(), cv::IMREAD_COLOR), small;
    if (m.empty()) continue;
    cv::resize(m, small, cv::Size(kTileSide, kTileSide), 0, 0, cv::INTER_AREA);
    tiles.push_back(small);
  }
  if (tiles.empty()) return "";
  core::write_png(out / "overlays.png", core::tile_grid(tiles, kSheetColumns));
  return "\nOverlays (masks: hand orange, object blue; retrieved mesh; hand yellow):\n\n"
         "![overlays](overlays.png)\n";
}

}  // namespace tograsp::mine
