// tograsp hops train | eval | predict
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include "context.hpp"

#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/dataset/network_input.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/nets/hops_eval.hpp"
#include "tograsp/nets/hops_predict.hpp"
#include "tograsp/nets/hops_train.hpp"
#include "tograsp/render/overlay.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

// Tables shaped like the paper's: one column per model (name=dir), one row per category.
std::string hops_eval(const CLI::App& cmd, const Context& ctx,
                      const std::vector<std::string>& models, nets::HopsEvalOptions o,
                      const std::string& out) {
  std::vector<std::pair<std::string, std::map<std::string, nets::HopsMetrics>>> results;
  std::vector<std::string> samples;  // per model, written with the tables once all have run
  for (const auto& m : models) {
    const auto eq = m.find('=');
    const std::string name =
        eq == std::string::npos ? std::filesystem::path(m).filename().string() : m.substr(0, eq);
    o.model = eq == std::string::npos ? m : m.substr(eq + 1);
    results.emplace_back(name, nets::evaluate_hops(o, &samples.emplace_back()));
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
                      {"object_reversed", r.object_reversed},
                      {"shape_f1", r.shape_f1},
                      {"hand", hand_json(r.hand)},
                      {"hand_without_object", hand_json(r.hand_without_object)}};
    }
  }
  std::string md =
      fmt::format("# HOPS evaluation on the {} split of {}\n", o.split, o.data.string());
  if (o.true_hand) md += "\nDiagnostic run: the object predictors were given the true hand.\n";
  if (!o.library.empty()) md += fmt::format("\nShapes retrieved from {}.\n", o.library.string());
  md += o.retrieval_temperature > 0
            ? fmt::format("\nShapes of the highest expected F1 (retrieval temperature {}).\n",
                          o.retrieval_temperature)
            : "\nShapes of the highest match logit (retrieval temperature 0).\n";
  // One row per category and model (models next to each other, as the paper's bars), one
  // column per metric (JSON pointer, heading).
  auto table = [&](const std::string& title,
                   const std::vector<std::pair<std::string, std::string>>& cols) {
    md += "\n## " + title + "\n\n| category | model | samples |";
    for (const auto& c : cols) md += " " + c.second + " |";
    md += "\n|---|---|---|";
    for (std::size_t k = 0; k < cols.size(); ++k) md += "---|";
    md += "\n";
    for (const auto& [cat, first] : results.front().second) {
      for (const auto& [name, per_cat] : results) {
        if (!per_cat.count(cat)) continue;
        md += fmt::format("| {} | {} | {} |", cat, name, per_cat.at(cat).samples);
        for (const auto& c : cols) {
          md += fmt::format(" {:.2f} |",
                            j[name][cat][nlohmann::json::json_pointer(c.first)].get<double>());
        }
        md += "\n";
      }
    }
  };
  table("Object pose, with / without the hand input and H-PC / H-JP (paper Figs. 5 and 8)",
        {{"/object_position_mm", "position (mm)"},
         {"/object_orientation_deg", "orientation (deg)"},
         {"/object_reversed", "end for end (share)"}});
  table("Shape retrieval F1 (paper Fig. 6)", {{"/shape_f1", "F1"}});
  table("Hand with / without the object (paper Fig. 7)",
        {{"/hand/hp_error_mm", "HP with O (mm)"},
         {"/hand_without_object/hp_error_mm", "HP without O (mm)"},
         {"/hand/joint_mae_deg", "joints with O (deg)"},
         {"/hand_without_object/joint_mae_deg", "joints without O (deg)"}});
  table("Hand pose with / without the object (position and orientation MAE)",
        {{"/hand/position_mm", "position with O (mm)"},
         {"/hand_without_object/position_mm", "position without O (mm)"},
         {"/hand/orientation_deg", "orientation with O (deg)"},
         {"/hand_without_object/orientation_deg", "orientation without O (deg)"}});
  for (std::size_t k = 0; k < results.size(); ++k)
    core::write_file_atomic(fs::path(out) / ("samples-" + results[k].first + ".jsonl"), samples[k]);
  core::write_file_atomic(std::filesystem::path(out) / "eval.json", j.dump(1) + "\n");
  core::write_file_atomic(std::filesystem::path(out) / "eval.md", md);
  ctx.save_settings(cmd, std::filesystem::path(out) / "settings-eval.json");
  return md;
}

namespace {

nlohmann::json hand_json(const hand::HandModel& model, const geometry::Pose& T,
                         const hand::Beta& beta) {
  nlohmann::json kp = nlohmann::json::array();
  for (const auto& k : hand::posed_keypoints(model, T, beta)) kp.push_back({k.x(), k.y(), k.z()});
  return {{"T_camera_hand", geometry::pose_to_json(T)},
          {"beta", std::vector<double>(beta.data(), beta.data() + hand::kJoints)},
          {"keypoints", kp}};
}

std::array<Eigen::Vector2d, hand::kKeypoints> project(const render::Camera& camera,
                                                      const hand::Keypoints& k) {
  std::array<Eigen::Vector2d, hand::kKeypoints> uv;
  for (int i = 0; i < hand::kKeypoints; ++i) uv[i] = camera.project(k[i]);
  return uv;
}

// One network input with what the overlay needs.
struct PredictInput {
  dataset::Batch batch;
  cv::Mat x;
  render::Camera camera;  // of x
  std::string category;
  nlohmann::json source;
  std::optional<hand::Keypoints> truth;            // dataset samples: the true hand
  std::optional<nets::HopsPrediction> prediction;  // a user's image: predicted as it is read
};

std::vector<PredictInput> predict_inputs(const PredictArgs& a, const Context& ctx,
                                         const nets::HopsPredictor& predictor) {
  const auto& o = predictor.options();
  std::vector<PredictInput> inputs;
  auto start = [&] {
    PredictInput in;
    in.batch.size = 1, in.batch.image_size = o.image_size, in.batch.crop_size = o.crop_size;
    return in;
  };
  if (a.data.empty()) {
    PredictInput in = start();
    in.category = a.category;
    ctx.categories().get(a.category, "--category");
    const cv::Mat image = core::read_image(a.image, cv::IMREAD_COLOR);
    const cv::Mat mask = core::read_image(a.mask, cv::IMREAD_GRAYSCALE);
    dataset::NetworkInput n;
    in.prediction = predictor.predict_image(
        image, mask, cv::Rect(a.hand_box[0], a.hand_box[1], a.hand_box[2], a.hand_box[3]),
        a.fov_deg, a.category, &n);
    in.x = n.x, in.camera = n.camera;
    in.source = {{"image", a.image}, {"mask", a.mask}, {"hand_box", a.hand_box}};
    inputs.push_back(std::move(in));
    return inputs;
  }
  std::map<int, nlohmann::json> records;
  for (auto& r : dataset::read_samples(a.data)) {
    const int i = r.value("index", -1);
    if (std::count(a.indices.begin(), a.indices.end(), i)) records[i] = std::move(r);
  }
  for (const int index : a.indices) {
    const auto it = records.find(index);
    if (it == records.end() || !it->second.contains("files"))
      throw InputError(a.data, "--index " + std::to_string(index), "a HOPS sample of the dataset");
    const nlohmann::json& r = it->second;
    PredictInput in = start();
    const fs::path shard = r.at("shard_dir").get<std::string>();
    auto png = [&](const char* key) {
      return core::read_image(shard / r.at("files").at(key).get<std::string>(), cv::IMREAD_COLOR);
    };
    in.x = png("x");
    dataset::append_images(in.batch, in.x, png("hand_crop"), png("object_only"), png("object_crop"),
                           dataset::json_box(r.at("crop_hand")),
                           dataset::json_box(r.at("crop_object")));
    in.category = r.at("category").get<std::string>();
    if (in.category.empty())
      throw InputError(a.data, "--index " + std::to_string(index), "a sample with an object");
    in.camera = predictor.camera();
    const auto& k = r.at("intrinsics");
    in.camera.fx = k[0], in.camera.fy = k[1], in.camera.cx = k[2], in.camera.cy = k[3];
    hand::Keypoints truth;
    for (int j = 0; j < hand::kKeypoints; ++j)
      for (int c = 0; c < 3; ++c) truth[j][c] = r.at("keypoints_3d")[j][c].get<double>();
    in.truth = truth;
    in.source = {{"data", a.data}, {"index", index}};
    inputs.push_back(std::move(in));
  }
  return inputs;
}

// X enlarged 4x: the retrieved mesh's silhouette at the predicted object pose, object axes,
// the predicted hand (yellow) and the true one (white) when known.
cv::Mat overlay(const PredictInput& in, const nets::HopsPrediction& p,
                const nets::HopsPredictor& predictor) {
  const double scale = 4;
  cv::Mat big;
  cv::resize(in.x, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  render::Camera cam = in.camera;
  cam.fx *= scale, cam.fy *= scale, cam.cx *= scale, cam.cy *= scale;
  cam.width = big.cols, cam.height = big.rows;
  const auto& lib = predictor.library();
  for (const auto& e : lib.entries(p.category)) {
    if (e.id == p.mesh_id)
      render::draw_silhouette(big, cam, lib.load(e).mesh, p.T_camera_object,
                              cv::Scalar(255, 120, 0));
  }
  render::draw_axes(big, cam, p.T_camera_object, 0.05);
  if (in.truth) render::draw_hand(big, project(cam, *in.truth), cv::Scalar(255, 255, 255));
  render::draw_hand(big,
                    project(cam, hand::posed_keypoints(predictor.hand(), p.T_camera_hand_refined,
                                                       p.beta_refined)),
                    cv::Scalar(0, 255, 255));
  const std::string label = fmt::format("{} {} p={:.2f}", p.category, p.mesh_id, p.probability);
  cv::rectangle(big, cv::Rect(0, 0, 10 + 9 * static_cast<int>(label.size()), 26),
                cv::Scalar(255, 255, 255), cv::FILLED);
  cv::putText(big, label, {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
  return big;
}

}  // namespace

void hops_predict(const CLI::App& cmd, const Context& ctx, const PredictArgs& a) {
  const bool from_data = !a.data.empty();
  if (from_data == !a.image.empty() || (from_data && a.indices.empty()) ||
      (!from_data &&
       (a.mask.empty() || a.hand_box.size() != 4 || a.category.empty() || a.lib.empty()))) {
    throw InputError("hops predict", "inputs",
                     "--data with --index, or --image with --hand-box x,y,w,h, --object-mask, "
                     "--category and --lib");
  }
  const std::string lib =
      from_data && a.lib.empty()
          ? dataset::read_manifest(a.data).at("sources").at("library").get<std::string>()
          : a.lib;
  const nets::HopsPredictor predictor(a.model, lib);
  const auto inputs = predict_inputs(a, ctx, predictor);
  nlohmann::json list = nlohmann::json::array();
  std::vector<cv::Mat> tiles;
  for (const auto& in : inputs) {
    const nets::HopsPrediction p =
        in.prediction ? *in.prediction : predictor.predict(in.batch, {in.category})[0];
    const auto& model = predictor.hand();
    const auto& c = in.camera;
    list.push_back({{"input", in.source},
                    {"camera",
                     {{"fx", c.fx},
                      {"fy", c.fy},
                      {"cx", c.cx},
                      {"cy", c.cy},
                      {"width", c.width},
                      {"height", c.height}}},
                    {"hand", hand_json(model, p.T_camera_hand_refined, p.beta_refined)},
                    {"hand_without_object", hand_json(model, p.T_camera_hand, p.beta)},
                    {"object",
                     {{"T_camera_object", geometry::pose_to_json(p.T_camera_object)},
                      {"category", p.category},
                      {"mesh_id", p.mesh_id},
                      {"probability", p.probability}}}});
    tiles.push_back(overlay(in, p, predictor));
  }
  const nlohmann::json j = {{"model", a.model}, {"predictions", list}};
  const fs::path out(a.out);
  core::make_directories(out);
  core::write_file_atomic(out / "prediction.json", j.dump(1) + "\n");
  core::write_png(out / "overlay.png", core::tile_grid(tiles, 2));
  ctx.save_settings(cmd, out / "settings-predict.json");
  spdlog::info("wrote {} and {}", (out / "prediction.json").string(),
               (out / "overlay.png").string());
}

void add_hops_commands(CLI::App& app, Context& ctx) {
  CLI::App* hops = app.add_subcommand("hops", "The hand-object pose and shape network");
  hops->require_subcommand(1);
  static nets::HopsTrainOptions t;
  static std::string data, out;
  static bool no_hand = false, no_refine = false, joints = false, no_augment = false,
              absolute = false, metric = false, constant_lr = false, no_boxes = false,
              no_hand_rotation = false, no_hand_crop = false;
  static std::vector<std::string> init, models;
  static nets::HopsEvalOptions eo;
  static std::string eval_out;
  auto* ev = hops->add_subcommand(
      "eval", "The paper's metrics per category, one column per model (Markdown + JSON)");
  ev->add_option("--model", models, "Model directory, optionally name=dir (repeatable)")
      ->required();
  ev->add_option("--data", eo.data, "Dataset directory")->required();
  ev->add_option("--split", eo.split, "Split to evaluate")->capture_default_str();
  ev->add_flag("--true-hand", eo.true_hand,
               "Diagnostic: give the object predictors the true hand, not the predicted one");
  ev->add_option("--library", eo.library,
                 "Retrieve shapes from this library (default: the data's; it must hold the "
                 "samples' meshes, e.g. more objects of the same seed)");
  add_retrieval_temperature_option(ev, eo.retrieval_temperature);
  ev->add_option("--out", eval_out, "Output directory")->required();
  ev->callback([&ctx, ev] {
    ctx.action = [&ctx, ev] { std::cout << hops_eval(*ev, ctx, models, eo, eval_out); };
  });

  static PredictArgs pa;
  auto* pr = hops->add_subcommand(
      "predict", "Hand and object pose, joint angles and mesh for one image (JSON + overlay PNG)");
  pr->add_option("--model", pa.model, "Model directory")->required();
  pr->add_option("--out", pa.out, "Output directory")->required();
  pr->add_option("--data", pa.data, "A dataset (with --index)");
  pr->add_option("--index", pa.indices, "Sample indices in --data (repeatable: one tile each)");
  pr->add_option("--image", pa.image, "An image (with --hand-box, --object-mask, --category)");
  pr->add_option("--hand-box", pa.hand_box, "Hand box in the image: x,y,w,h (pixels)")
      ->delimiter(',')
      ->expected(4);
  pr->add_option("--object-mask", pa.mask, "Object mask image (non-zero: object)");
  pr->add_option("--category", pa.category, "Object category, to retrieve its meshes");
  pr->add_option("--lib", pa.lib, "Library to retrieve from (default for --data: its own)");
  pr->add_option("--fov", pa.fov_deg, "Horizontal field of view of --image (degrees)")
      ->check(CLI::Range(5.0, 150.0));
  pr->callback([&ctx, pr] { ctx.action = [&ctx, pr] { hops_predict(*pr, ctx, pa); }; });

  auto* tr = hops->add_subcommand(
      "train", "Train on a synthetic dataset (checkpoints, curve, metrics in --out)");
  tr->add_option("--data", data, "Dataset directory (from 'synth generate')")->required();
  tr->add_option("--out", out, "Model directory")->required();
  tr->add_option("--epochs", t.epochs,
                 "Epochs (0 with --init: no training, the batch-norm "
                 "statistics of its weights settled)");
  tr->add_option("--batch", t.batch_size, "Batch size")->check(CLI::Range(1, 4096));
  tr->add_option("--lr", t.learning_rate, "Adam learning rate");
  tr->add_option("--position-weight", t.position_weight,
                 "Weight of the position MSE terms (metres; 1: the paper's plain sum)");
  tr->add_flag("--resume", t.resume, "Continue from the last checkpoint in --out");
  tr->add_option("--batch-norm-batches", t.batch_norm_batches,
                 "Training batches averaged for the batch-norm statistics after each epoch (0: "
                 "the running averages)")
      ->check(CLI::Range(0, 100000));
  tr->add_flag("--constant-lr", constant_lr,
               "A constant rate (default: cosine decay over --epochs)");
  tr->add_flag("--no-augment", no_augment, "No colour or box jitter");
  tr->add_flag("--no-hand-input", no_hand,
               "Ablation (Fig. 5): the object predictor without the hand");
  tr->add_flag("--no-refinement", no_refine,
               "Ablation (Fig. 7): no object-informed hand refinement");
  tr->add_flag("--hand-joints", joints,
               "Ablation (Fig. 8): H-JP, joint positions as the hand input");
  tr->add_flag("--absolute-object-position", absolute,
               "The object position without the hand's as its anchor (default: anchored)");
  tr->add_flag("--metric-positions", metric,
               "Positions regressed in camera-frame metres (default: image position + log depth)");
  tr->add_flag("--no-crop-boxes", no_boxes,
               "The position heads without the crops' boxes (the paper's inputs; default: with)");
  tr->add_flag(
      "--no-position-hand-rotation", no_hand_rotation,
      "o_p given the hand's position only, as in the paper (default: and its orientation)");
  tr->add_flag("--no-position-hand-crop", no_hand_crop,
               "The hand's position heads read X and the boxes only, as in the paper (default: "
               "and the hand crop's features)");
  tr->add_option("--init", init,
                 "Start from this model directory's weights wherever names and shapes match "
                 "(a new run only; the rest as seeded); repeated: the mean of their weights "
                 "(models of one network)");
  add_dist_options(tr, t.dist);
  tr->callback([&ctx, tr] {
    ctx.action = [&ctx, tr] {
      t.data = data;
      t.network.object_position_relative = !absolute;
      t.network.image_positions = !metric;
      t.out = out;
      t.seed = ctx.seed;
      t.augment = !no_augment;
      t.cosine_rate = !constant_lr;
      t.network.object_uses_hand = !no_hand;
      t.network.hand_refinement = !no_refine;
      t.network.hand_as_joints = joints;
      t.network.crop_boxes = !no_boxes;
      t.network.position_hand_rotation = !no_hand_rotation;
      t.network.hand_position_crop = !no_hand_crop;
      t.init.assign(init.begin(), init.end());
      resolve_dist(*tr, t.dist);
      const auto s = nets::train_hops(t);
      if (t.dist.rank != 0) return;  // rank 0 writes
      ctx.save_settings(*tr, std::filesystem::path(out) / "settings.json");
      if (s.epochs_run > 0)
        spdlog::info("{} epochs, last train loss {:.4f}, validation {}, {:.1f} samples/s",
                     s.epochs_run, s.last_train_loss, loss_text(s.last_val_loss),
                     s.samples_per_second);
    };
  });
}

}  // namespace tograsp::cli
