// tograsp hops train | eval | predict
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include "context.hpp"

#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/dataset/network_input.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/nets/hops_eval.hpp"
#include "tograsp/nets/hops_predict.hpp"
#include "tograsp/nets/hops_trainer.hpp"
#include "tograsp/render/overlay.hpp"

namespace tograsp::cli {

namespace {

namespace fs = std::filesystem;
using core::InputError;

// Tables shaped like the paper's: one column per model (name=dir), one row per category.
void eval(const CLI::App& cmd, const Context& ctx, const std::vector<std::string>& models,
          const std::string& data, const std::string& split, const std::string& out) {
  std::vector<std::pair<std::string, std::map<std::string, nets::HopsMetrics>>> results;
  for (const auto& m : models) {
    const auto eq = m.find('=');
    const std::string name =
        eq == std::string::npos ? std::filesystem::path(m).filename().string() : m.substr(0, eq);
    const std::string dir = eq == std::string::npos ? m : m.substr(eq + 1);
    results.emplace_back(name, nets::evaluate_hops({dir, data, split}));
  }
  auto hand_json = [](const nets::HandMetrics& h) {
    return nlohmann::json{{"position_mm", h.position_mm},
                          {"orientation_deg", h.orientation_deg},
                          {"joint_mae_deg", h.joint_mae_deg},
                          {"hp_error_mm", h.hp_error_mm}};
  };
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, per_cat] : results) {
    for (const auto& [cat, r] : per_cat) {
      j[name][cat] = {{"samples", r.samples},
                      {"object_position_mm", r.object_position_mm},
                      {"object_orientation_deg", r.object_orientation_deg},
                      {"shape_f1", r.shape_f1},
                      {"hand", hand_json(r.hand)},
                      {"hand_without_object", hand_json(r.hand_without_object)}};
    }
  }
  std::string md = fmt::format("# HOPS evaluation on the {} split of {}\n", split, data);
  // One row per category, for each model the columns (JSON pointer, heading).
  auto table = [&](const std::string& title,
                   const std::vector<std::pair<std::string, std::string>>& cols) {
    md += "\n## " + title + "\n\n| category | samples |";
    for (const auto& [name, per_cat] : results) {
      for (const auto& c : cols) md += " " + name + " " + c.second + " |";
    }
    md += "\n|---|---|";
    for (std::size_t k = 0; k < results.size() * cols.size(); ++k) md += "---|";
    md += "\n";
    for (const auto& [cat, first] : results.front().second) {
      md += fmt::format("| {} | {} |", cat, first.samples);
      for (const auto& [name, per_cat] : results) {
        for (const auto& c : cols) {
          md += per_cat.count(cat)
                    ? fmt::format(" {:.2f} |",
                                  j[name][cat][nlohmann::json::json_pointer(c.first)].get<double>())
                    : " - |";
        }
      }
      md += "\n";
    }
  };
  table(
      "Object pose, with / without the hand input and H-PC / H-JP (paper Figs. 5 and 8)",
      {{"/object_position_mm", "position (mm)"}, {"/object_orientation_deg", "orientation (deg)"}});
  table("Shape retrieval F1 (paper Fig. 6)", {{"/shape_f1", "F1"}});
  table("Hand with / without the object (paper Fig. 7)",
        {{"/hand/hp_error_mm", "HP with O (mm)"},
         {"/hand_without_object/hp_error_mm", "HP without O (mm)"},
         {"/hand/joint_mae_deg", "joints with O (deg)"},
         {"/hand_without_object/joint_mae_deg", "joints without O (deg)"},
         {"/hand/orientation_deg", "orientation with O (deg)"},
         {"/hand_without_object/orientation_deg", "orientation without O (deg)"}});
  core::write_file_atomic(std::filesystem::path(out) / "eval.json", j.dump(1) + "\n");
  core::write_file_atomic(std::filesystem::path(out) / "eval.md", md);
  ctx.save_settings(cmd, std::filesystem::path(out) / "settings-eval.json");
  std::cout << md;
}

nlohmann::json pose_json(const geometry::Pose& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

nlohmann::json hand_json(const hand::HandModel& model, const geometry::Pose& T,
                         const hand::Beta& beta) {
  nlohmann::json kp = nlohmann::json::array();
  for (const auto& k : hand::posed_keypoints(model, T, beta)) kp.push_back({k.x(), k.y(), k.z()});
  return {{"T_camera_hand", pose_json(T)},
          {"beta", std::vector<double>(beta.data(), beta.data() + hand::kJoints)},
          {"keypoints", kp}};
}

std::array<Eigen::Vector2d, hand::kKeypoints> project(const render::Camera& camera,
                                                      const hand::Keypoints& k) {
  std::array<Eigen::Vector2d, hand::kKeypoints> uv;
  for (int i = 0; i < hand::kKeypoints; ++i) uv[i] = camera.project(k[i]);
  return uv;
}

struct PredictArgs {
  std::string model, out, data, image, mask, lib, category;
  std::vector<int> hand_box;
  int index = -1;
  double fov_deg = 50;
};

// One image through HOPS: a dataset sample, or a user's image with a hand box and an object
// mask. Writes prediction.json and overlay.png (X enlarged: retrieved mesh silhouette at the
// predicted object pose, object axes, predicted hand; the true hand in white for samples).
void predict(const CLI::App& cmd, const Context& ctx, const PredictArgs& a) {
  const bool from_data = !a.data.empty();
  if (from_data == !a.image.empty() || (from_data && a.index < 0) ||
      (!from_data &&
       (a.mask.empty() || a.hand_box.size() != 4 || a.category.empty() || a.lib.empty()))) {
    throw InputError("hops predict", "inputs",
                     "--data with --index, or --image with --hand-box x,y,w,h, --object-mask, "
                     "--category and --lib");
  }
  std::string lib = a.lib;
  nlohmann::json record;
  if (from_data) {
    if (lib.empty())
      lib = dataset::read_manifest(a.data).at("sources").at("library").get<std::string>();
    for (auto& r : dataset::read_samples(a.data))
      if (r.value("index", -1) == a.index) record = std::move(r);
    if (record.is_null() || !record.contains("files"))
      throw InputError(a.data, "--index " + std::to_string(a.index),
                       "a HOPS sample of the dataset");
  }
  const nets::HopsPredictor predictor(a.model, lib);
  const auto& o = predictor.options();
  dataset::Batch b;
  b.size = 1, b.image_size = o.image_size, b.crop_size = o.crop_size;
  render::Camera camera = predictor.camera();
  std::string category = a.category;
  cv::Mat x;
  if (from_data) {
    const fs::path shard = record.at("shard_dir").get<std::string>();
    auto png = [&](const char* key) {
      const fs::path f = shard / record.at("files").at(key).get<std::string>();
      cv::Mat m = cv::imread(f.string(), cv::IMREAD_COLOR);
      if (m.empty()) throw InputError(f.string(), "", "a readable PNG");
      return m;
    };
    x = png("x");
    dataset::append_images(b, x, png("hand_crop"), png("object_only"), png("object_crop"));
    category = record.at("category").get<std::string>();
    const auto& in = record.at("intrinsics");
    camera.fx = in[0], camera.fy = in[1], camera.cx = in[2], camera.cy = in[3];
  } else {
    ctx.categories().get(category, "--category");
    const cv::Mat image = cv::imread(a.image, cv::IMREAD_COLOR);
    if (image.empty()) throw InputError(a.image, "", "a readable image");
    const cv::Mat mask = cv::imread(a.mask, cv::IMREAD_GRAYSCALE);
    if (mask.empty()) throw InputError(a.mask, "", "a readable mask image");
    if (!(a.fov_deg > 5 && a.fov_deg < 150))
      throw InputError("--fov", std::to_string(a.fov_deg), "5 to 150 degrees");
    const auto in = dataset::network_input(
        image, mask, cv::Rect(a.hand_box[0], a.hand_box[1], a.hand_box[2], a.hand_box[3]),
        render::Camera::with_fov(image.cols, image.rows, a.fov_deg * M_PI / 180), o.image_size,
        o.crop_size);
    x = in.x;
    dataset::append_images(b, in.x, in.hand_crop, in.object_only, in.object_crop);
    camera = in.camera;
  }
  nets::HopsPrediction p = predictor.predict(b, {category})[0];
  if (!from_data) p = nets::for_camera(p, predictor.camera(), camera);

  const auto& model = predictor.hand();
  nlohmann::json j = {{"model", a.model},
                      {"input", from_data ? nlohmann::json{{"data", a.data}, {"index", a.index}}
                                          : nlohmann::json{{"image", a.image}, {"mask", a.mask}}},
                      {"camera",
                       {{"fx", camera.fx},
                        {"fy", camera.fy},
                        {"cx", camera.cx},
                        {"cy", camera.cy},
                        {"width", camera.width},
                        {"height", camera.height}}},
                      {"hand", hand_json(model, p.T_camera_hand_refined, p.beta_refined)},
                      {"hand_without_object", hand_json(model, p.T_camera_hand, p.beta)},
                      {"object",
                       {{"T_camera_object", pose_json(p.T_camera_object)},
                        {"category", p.category},
                        {"mesh_id", p.mesh_id},
                        {"probability", p.probability}}}};

  const double scale = 4;
  cv::Mat big;
  cv::resize(x, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  const auto& library = predictor.library();
  const auto entry = library.entries(p.category);
  const auto mesh = std::find_if(entry.begin(), entry.end(),
                                 [&](const objects::ObjectEntry& e) { return e.id == p.mesh_id; });
  render::Camera big_camera = camera;
  big_camera.fx *= scale, big_camera.fy *= scale, big_camera.cx *= scale, big_camera.cy *= scale;
  big_camera.width = big.cols, big_camera.height = big.rows;
  render::draw_silhouette(big, big_camera, library.load(*mesh).mesh, p.T_camera_object,
                          cv::Scalar(255, 120, 0));
  render::draw_axes(big, big_camera, p.T_camera_object, 0.05);
  if (from_data) {
    hand::Keypoints truth;
    for (int k = 0; k < hand::kKeypoints; ++k)
      for (int c = 0; c < 3; ++c) truth[k][c] = record.at("keypoints_3d")[k][c].get<double>();
    render::draw_hand(big, project(big_camera, truth), cv::Scalar(255, 255, 255));
  }
  render::draw_hand(
      big,
      project(big_camera, hand::posed_keypoints(model, p.T_camera_hand_refined, p.beta_refined)),
      cv::Scalar(0, 255, 255));
  cv::putText(big, fmt::format("{} {} p={:.2f}", p.category, p.mesh_id, p.probability), {6, 18},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);

  const fs::path out(a.out);
  fs::create_directories(out);
  core::write_file_atomic(out / "prediction.json", j.dump(1) + "\n");
  core::write_atomic_with(out / "overlay.png", [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), big))
      throw core::IoError((out / "overlay.png").string() + ": cannot write PNG");
  });
  ctx.save_settings(cmd, out / "settings-predict.json");
  std::cout << j.dump(1) << "\n";
}

}  // namespace

void add_hops_commands(CLI::App& app, Context& ctx) {
  CLI::App* hops = app.add_subcommand("hops", "The hand-object pose and shape network");
  hops->require_subcommand(1);
  static nets::TrainOptions t;
  static std::string data, out;
  static bool no_hand = false, no_refine = false, joints = false, no_augment = false;
  static std::vector<std::string> models;
  static std::string split = "test", eval_out;
  auto* ev = hops->add_subcommand(
      "eval", "The paper's metrics per category, one column per model (Markdown + JSON)");
  ev->add_option("--model", models, "Model directory, optionally name=dir (repeatable)")
      ->required();
  ev->add_option("--data", data, "Dataset directory")->required();
  ev->add_option("--split", split, "Split to evaluate");
  ev->add_option("--out", eval_out, "Output directory")->required();
  ev->callback(
      [&ctx, ev] { ctx.action = [&ctx, ev] { eval(*ev, ctx, models, data, split, eval_out); }; });

  static PredictArgs pa;
  auto* pr = hops->add_subcommand(
      "predict", "Hand and object pose, joint angles and mesh for one image (JSON + overlay PNG)");
  pr->add_option("--model", pa.model, "Model directory")->required();
  pr->add_option("--out", pa.out, "Output directory")->required();
  pr->add_option("--data", pa.data, "A dataset (with --index)");
  pr->add_option("--index", pa.index, "Sample index in --data");
  pr->add_option("--image", pa.image, "An image (with --hand-box, --object-mask, --category)");
  pr->add_option("--hand-box", pa.hand_box, "Hand box in the image: x,y,w,h (pixels)")
      ->delimiter(',')
      ->expected(4);
  pr->add_option("--object-mask", pa.mask, "Object mask image (non-zero: object)");
  pr->add_option("--category", pa.category, "Object category, to retrieve its meshes");
  pr->add_option("--lib", pa.lib, "Library to retrieve from (default for --data: its own)");
  pr->add_option("--fov", pa.fov_deg, "Horizontal field of view of --image (degrees)");
  pr->callback([&ctx, pr] { ctx.action = [&ctx, pr] { predict(*pr, ctx, pa); }; });

  auto* tr = hops->add_subcommand(
      "train", "Train on a synthetic dataset (checkpoints, curve, metrics in --out)");
  tr->add_option("--data", data, "Dataset directory (from 'synth generate')")->required();
  tr->add_option("--out", out, "Model directory")->required();
  tr->add_option("--epochs", t.epochs, "Epochs");
  tr->add_option("--batch", t.batch_size, "Batch size")->check(CLI::Range(1, 4096));
  tr->add_option("--lr", t.learning_rate, "Adam learning rate");
  tr->add_flag("--resume", t.resume, "Continue from the last checkpoint in --out");
  tr->add_flag("--no-augment", no_augment, "No colour or box jitter");
  tr->add_flag("--no-hand-input", no_hand,
               "Ablation (Fig. 5): the object predictor without the hand");
  tr->add_flag("--no-refinement", no_refine,
               "Ablation (Fig. 7): no object-informed hand refinement");
  tr->add_flag("--hand-joints", joints,
               "Ablation (Fig. 8): H-JP, joint positions as the hand input");
  tr->callback([&ctx, tr] {
    ctx.action = [&ctx, tr] {
      t.data = data;
      t.out = out;
      t.seed = ctx.seed;
      t.augment = !no_augment;
      t.network.object_uses_hand = !no_hand;
      t.network.hand_refinement = !no_refine;
      t.network.hand_as_joints = joints;
      const auto s = nets::train_hops(t);
      ctx.save_settings(*tr, std::filesystem::path(out) / "settings.json");
      spdlog::info("{} epochs, last train loss {:.4f}, validation {:.4f}, {:.1f} samples/s",
                   s.epochs_run, s.last_train_loss, s.last_val_loss, s.samples_per_second);
    };
  });
}

}  // namespace tograsp::cli
