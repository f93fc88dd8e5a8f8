#include "models.hpp"

#include <fmt/format.h>

#include <cstdlib>

#include "conversion.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/nets/tog.hpp"
#include "tograsp/nets/tog_data.hpp"
#include "tograsp/objects/import.hpp"
#include "tograsp/objects/procedural_library.hpp"

namespace tograsp::python {

namespace {

fs::path default_models() {
  const char* env = std::getenv("TOGRASP_MODELS");
  return env && *env ? fs::path(env) : fs::path(TOGRASP_MODELS_DIR);
}

}  // namespace

Models::Models(const std::optional<fs::path>& path)
    : dir_(existing(path ? *path : default_models(), "a models folder")) {
  if (!fs::is_directory(dir_))
    throw core::InputError(dir_.string(), "", "a models folder (togt/, togs/, hops/, ...)");
}

fs::path Models::library_or_release(const std::optional<fs::path>& library) {
  return library ? existing(*library, "an object library")
                 : objects::release_library(dir_, categories_);
}

GraspResult Models::grasp(const robot::View& view, const robot::GraspRequest& rq,
                          const grasp::Gripper& gripper, const robot::RobotConfig& robot,
                          const std::string& where) {
  std::unique_ptr<robot::ArmIk> ik;
  if (!robot.urdf.empty())
    ik = std::make_unique<robot::ArmIk>(robot.urdf, robot.base_link, robot.tip_link);
  auto scorer_for = [&](const std::string& category) {
    return scorers_.scorer(dir_, category, rq.task, gripper);
  };
  const auto out =
      robot::grasp_in_view(view, rq, categories_, gripper, robot, ik.get(), scorer_for, where);
  GraspResult r;
  r.category = out.category, r.task = rq.task, r.found_by = out.found_by, r.choice = out.choice;
  r.fallback = out.selection.fallback;
  r.seconds = out.selection.seconds;
  r.counts = out.selection.counts.named();
  r.T_input_camera = view.T_input_camera.matrix();
  r.T_camera_object = out.segmentation.T_camera_object.matrix();
  r.object_points = static_cast<int>(out.segmentation.points.size());
  if (out.tag) r.tag_id = out.tag->id;
  for (const auto& g : out.selection.top)
    r.grasps.push_back({(view.T_input_camera * g.T_camera_gripper).matrix(),
                        g.T_camera_gripper.matrix(), g.T_object_gripper.matrix(),
                        g.T_base_gripper.matrix(), g.opening, g.task, g.stability, g.score,
                        g.g.point, g.g.normal, g.g.roll, g.g.offset, g.joints});
  return r;
}

std::pair<std::vector<float>, std::vector<float>> Models::regions(const geometry::Mesh& mesh,
                                                                  const std::string& category,
                                                                  const std::string& task,
                                                                  const grasp::Gripper& g,
                                                                  int rolls, bool force) {
  const auto& c = categories_.get(category, "category");
  categories_.category_of_task(task, category, "task");
  if (!force) objects::require_category_fit(mesh, c, "mesh");
  const auto grid = geometry::voxelize_solid(mesh, geometry::fit_frame(geometry::bounds(mesh)));
  const robot::TogModels m = scorers_.models(dir_, g);
  return {nets::face_scores(*m.togt, mesh, grid, m.togt->task_index(category, task), rolls),
          nets::face_scores(*m.togs, mesh, grid, -1, rolls)};
}

const nets::HopsPredictor& Models::hops(const std::optional<fs::path>& library) {
  std::lock_guard<std::mutex> lock(mutex_);
  const fs::path lib = library_or_release(library);
  if (!hops_ || hops_library_ != lib) {
    hops_ = std::make_unique<nets::HopsPredictor>(existing(dir_ / "hops", "HOPS"), lib);
    hops_library_ = lib;
  }
  return *hops_;
}

mine::ImageMiner& Models::miner(const std::string& hand, double fov, double min_probability,
                                double max_offset, const std::optional<fs::path>& library) {
  std::lock_guard<std::mutex> lock(mutex_);
  const fs::path lib = library_or_release(library);
  const std::string key =
      fmt::format("{}\n{}\n{}\n{}\n{}", hand, fov, min_probability, max_offset, lib.string());
  auto& m = miners_[key];
  if (!m) {
    mine::MineOptions o;
    mine::use_models(o, dir_, hand);
    o.library = lib, o.fov_deg = fov;
    o.min_probability = min_probability, o.max_offset = max_offset;
    existing(o.hops_model, "HOPS");
    m = std::make_unique<mine::ImageMiner>(o, categories_);
  }
  return *m;
}

const hands::Detector& Models::detector(bool full, int max_hands) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto& d = detectors_[{full, max_hands}];
  if (!d) {
    hands::DetectorOptions o;
    o.full = full, o.max_hands = max_hands;
    d = std::make_unique<hands::Detector>(existing(dir_ / "mediapipe", "MediaPipe Hands"), o);
  }
  return *d;
}

Models& default_models_instance() {
  static Models m(std::nullopt);
  return m;
}

}  // namespace tograsp::python
