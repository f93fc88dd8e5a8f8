#include "tograsp/nets/hops_train.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/geometry/symmetry.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/grasp/eigengrasp.hpp"
#include "tograsp/nets/hops.hpp"
#include "tograsp/nets/hops_losses.hpp"
#include "tograsp/objects/library.hpp"

#include "checkpoint.hpp"
#include "distributed.hpp"

namespace tograsp::nets {

namespace fs = std::filesystem;
namespace nn = torch::nn;
using core::InputError;

namespace {

// The library's voxel grids, by "category/id", as N x 1 x V^3 float tensors.
class VoxelCache {
 public:
  // `manifest`: the dataset's; hand-only datasets (FHB) name no library.
  explicit VoxelCache(const nlohmann::json& manifest) {
    if (!manifest.at("sources").contains("library")) return;
    lib_ = objects::Library::open(manifest.at("sources").at("library").get<std::string>());
    for (const auto& e : lib_->entries()) entries_[e.category + "/" + e.id] = e;
  }
  torch::Tensor batch(const std::vector<std::string>& categories,
                      const std::vector<std::string>& ids) {
    std::vector<torch::Tensor> grids;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const std::string key = categories[i] + "/" + ids[i];
      auto it = cache_.find(key);
      if (it == cache_.end()) {
        const auto e = entries_.find(key);
        if (e == entries_.end()) {
          throw InputError(lib_ ? lib_->dir().string() : "dataset manifest", "object " + key,
                           "an object of the dataset's library");
        }
        it = cache_.emplace(key, voxel_tensor(lib_->load_voxels(e->second))).first;
      }
      grids.push_back(it->second);
    }
    return torch::stack(grids);
  }

 private:
  std::optional<objects::Library> lib_;
  std::map<std::string, objects::ObjectEntry> entries_;
  std::map<std::string, torch::Tensor> cache_;
};

// The categories and mesh ids of the batch's samples `with`.
std::pair<std::vector<std::string>, std::vector<std::string>> meshes_of(
    const dataset::Batch& b, const std::vector<int64_t>& with) {
  std::vector<std::string> cats, ids;
  for (const int64_t i : with) cats.push_back(b.category[i]), ids.push_back(b.mesh_id[i]);
  return {cats, ids};
}

geometry::Symmetry symmetry_for(const objects::CategoryRegistry& reg, const std::string& c) {
  return reg.get(c, "dataset category").symmetry;
}

// The rate of epoch `epoch` (0-based) of `epochs` under cosine decay: `base` at epoch 0, falling
// to about base * (pi / 2 epochs)^2 at the last; `base` when epochs <= 1.
double cosine_learning_rate(double base, int epoch, int epochs) {
  if (epochs <= 1) return base;
  return base * 0.5 * (1 + std::cos(M_PI * epoch / epochs));
}

}  // namespace

HopsTrainSummary train_hops(const HopsTrainOptions& o) {
  if (o.epochs < 0 || (o.epochs == 0 && o.init.empty()))
    throw InputError(
        "--epochs", std::to_string(o.epochs),
        "at least 1 (0 only with --init: its weights, batch norm settled, no training)");
  if (!(o.position_weight > 0))
    throw InputError("--position-weight", fmt::format("{}", o.position_weight),
                     "a positive weight");
  if (!(o.learning_rate > 0))
    throw InputError("--lr", std::to_string(o.learning_rate), "a positive rate");
  std::vector<fs::path> init;
  for (const auto& dir : o.init) init.push_back(dir / "last.pt");
  for (const auto& file : init) checkpoint_options(file);  // named before the dataset
  const nlohmann::json manifest = dataset::read_manifest(o.data);
  HopsOptions net_options = o.network;
  net_options.image_size = manifest.at("config").at("image_size").get<int>();
  net_options.crop_size = manifest.at("config").at("crop_size").get<int>();
  net_options.fov_deg = manifest.at("config").at("fov_deg").get<double>();
  const auto reg = objects::CategoryRegistry::builtin();
  const std::vector<std::string> categories = reg.names();
  VoxelCache voxels(manifest);

  o.dist.check();
  HopsNet net = seeded<HopsNet>(o.seed, net_options);
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(o.learning_rate));
  const fs::path ckpt = o.out / "last.pt", opt_file = o.out / "last.optimizer.pt",
                 log_file = o.out / "metrics.jsonl";
  TrainingStart at = start_training(ckpt, opt_file, log_file, o.resume, adam,
                                    [&] { return load_checkpoint(ckpt, net, categories); });
  if (!at.resumed && !init.empty()) {
    const auto [copied, kept] = init_from_checkpoint(init, net, categories);
    spdlog::info("{}: {} tensors copied{}, {} left as seeded", o.init[0].string(), copied,
                 init.size() > 1 ? fmt::format(" (the mean of {} models)", init.size()) : "", kept);
  }
  dataset::ReaderOptions ro;
  ro.batch_size = o.batch_size;
  ro.seed = o.seed;
  ro.augment = o.augment;
  ro.shares = o.dist.world * o.dist.accumulate;
  ro.share_first = o.dist.rank * o.dist.accumulate;
  ro.share_count = o.dist.accumulate;
  dataset::Reader train(o.data, ro);
  dataset::ReaderOptions plain = ro;  // the training split, unaugmented, whole (batch norm)
  plain.augment = false;
  plain.shares = plain.share_count = 1;
  plain.share_first = 0;
  ro.shares = ro.share_count = 1;
  ro.share_first = 0;
  ro.split = "val";
  ro.augment = false;
  ro.shuffle = false;
  std::unique_ptr<dataset::Reader> val;
  try {
    val = std::make_unique<dataset::Reader>(o.data, ro);
  } catch (const InputError&) {
    spdlog::warn("{}: no validation samples: no validation loss", o.data.string());
  }
  DataParallel parallel(o.dist, net->parameters(), adam);
  auto sym = [&](const std::string& c) { return symmetry_for(reg, c); };
  const hand::HandModel hand_model(grasp::builtin_hand_config().hand_length);
  const auto keypoints_of = [&](const torch::Tensor& p, const torch::Tensor& w,
                                const torch::Tensor& beta) {
    return hand_keypoints(hand_model, p, w, beta);
  };
  // One pass; with `learn`, ground-truth hand inputs (W_H with Euler noise) and Adam steps.
  // Validation metrics (paper units): position MAE of the object and the refined hand (mm),
  // the object's orientation error with its category's symmetry and the joint-angle MAE (deg);
  // sums over samples, then means.
  struct Validation {
    double object_mm = 0, object_deg = 0, hand_mm = 0, joints_deg = 0;
    int64_t objects = 0, hands = 0;
  };
  auto run = [&](dataset::Reader& reader, int epoch, bool learn, std::size_t* samples,
                 Validation* metrics) {
    net->train(learn);
    std::optional<torch::NoGradGuard> no_grad;
    if (!learn) no_grad.emplace();
    double sum = 0, seen = 0;
    int batches = 0;
    reader.start_epoch(epoch);
    dataset::Batch b;
    // One step per global batch: this rank's shares (one batch each), their gradients summed
    // over shares and ranks; each loss is weighted by its share of the global batch.
    const int shares = learn ? o.dist.accumulate : 1;
    // Validation reads in epoch 0's fixed order: its label names no epoch.
    core::Progress progress(learn ? fmt::format("hops train epoch {}", epoch) : "hops validation",
                            reader.size(), std::chrono::seconds(30));
    for (int k = 0; reader.next(b); k = (k + 1) % shares) {
      progress.tick(static_cast<std::size_t>(b.size));
      if (k == 0) {
        ++batches;
        if (learn) adam.zero_grad();
      }
      if (b.size == 0) {
        if (learn && k == shares - 1) parallel.step();
        continue;
      }
      HopsInput in = to_input(b);
      const HopsTargets t = to_targets(b);
      if (learn) {
        std::vector<float> noise(static_cast<std::size_t>(9 * b.size));
        for (int i = 0; i < b.size; ++i) {
          // Per sample, so that ranks and shares draw what one process draws.
          core::Rng rng =
              core::Rng(o.seed).derive(fmt::format("hand-noise/{}/{}", epoch, b.index[i]));
          const double k = o.hand_noise_deg * M_PI / 180;
          const Eigen::Matrix3f r =
              geometry::rotation_from_euler(
                  Eigen::Vector3d(rng.uniform(-k, k), rng.uniform(-k, k), rng.uniform(-k, k)))
                  .cast<float>();
          Eigen::Map<Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(noise.data() + 9 * i) = r;
        }
        const auto noisy =
            torch::bmm(torch::from_blob(noise.data(), {b.size, 3, 3}, torch::kFloat32), t.w_hand);
        in.p_hand = t.p_hand;
        in.w_hand = noisy;
        // H-JP sees the same perturbed hand as H-PC, so that the ablation compares inputs only.
        if (net_options.hand_as_joints)
          in.keypoints = rotate_keypoints(t.keypoints, t.p_hand, t.w_hand, noisy);
      } else {
        in.keypoints_of = keypoints_of;  // validation uses the network's own hand, as inference
      }
      const HopsOutput out = net->forward(in);
      HopsLosses l = hops_losses(out, t, sym, o.position_weight);
      // Siamese shape loss: each image matches its own mesh and no other in the batch (samples
      // with an object only).
      const std::vector<int64_t> with = object_samples(b.category);
      const auto idx = torch::tensor(with, torch::kLong);
      const auto [cats, ids] = meshes_of(b, with);
      auto total = l.total;
      if (!with.empty()) {
        const int64_t m = static_cast<int64_t>(with.size());
        const auto dm = net->encode_voxels(voxels.batch(cats, ids));
        std::vector<float> pairs(static_cast<std::size_t>(m * m));
        for (int64_t i = 0; i < m; ++i)
          for (int64_t j = 0; j < m; ++j)
            pairs[i * m + j] = ids[i] == ids[j] && cats[i] == cats[j] ? 1.f : 0.f;
        // Cloned: autograd keeps the target for the backward pass, after `pairs` is gone.
        const auto same = torch::from_blob(pairs.data(), {m, m}, torch::kFloat32).clone();
        const auto shape = out.shape.index_select(0, idx);
        total = total + torch::binary_cross_entropy_with_logits(net->match_logits(shape, dm), same);
      }
      if (learn) {
        total = total * (static_cast<double>(b.size) / b.global_size);
        total.backward();
        if (k == shares - 1) parallel.step();
      }
      if (metrics) {
        metrics->hand_mm +=
            1000 * (out.p_hand_refined - t.p_hand).abs().mean(1).sum().item<double>();
        metrics->joints_deg +=
            180 / M_PI * (out.beta_refined - t.beta).abs().mean(1).sum().item<double>();
        metrics->hands += b.size;
        if (!with.empty()) {
          metrics->object_mm +=
              1000 * (out.p_object.index_select(0, idx) - t.p_object.index_select(0, idx))
                         .abs()
                         .mean(1)
                         .sum()
                         .item<double>();
          metrics->objects += static_cast<int64_t>(with.size());
          for (const int64_t i : with)
            metrics->object_deg += geometry::orientation_error_deg(
                matrix_at(out.w_object, i), matrix_at(t.w_object, i),
                sym(b.category[static_cast<std::size_t>(i)]));
        }
      }
      sum += total.item<double>();
      seen += b.size;
    }
    if (learn) sum = parallel.sum(sum), seen = parallel.sum(seen);  // every rank's
    if (samples) *samples += static_cast<std::size_t>(seen);
    return batches ? sum / batches : 0.0;
  };
  // Batch-norm statistics of each epoch's final weights, averaged over unaugmented training
  // batches. The running averages (momentum 0.1) follow the last few steps' batches, and the
  // validation errors swung by a factor of two from epoch to epoch with them.
  std::unique_ptr<dataset::Reader> settle_reader;
  if (o.batch_norm_batches > 0) settle_reader = std::make_unique<dataset::Reader>(o.data, plain);
  const auto settle_batch_norm = [&](int epoch) {
    if (!settle_reader) return;
    std::vector<nn::BatchNormOptions*> norms;
    for (const auto& m : net->modules(false)) {
      nn::BatchNormOptions* opt = nullptr;
      if (auto* b = m->as<nn::BatchNorm2d>()) b->reset_running_stats(), opt = &b->options;
      if (auto* b = m->as<nn::BatchNorm3d>()) b->reset_running_stats(), opt = &b->options;
      if (opt) opt->momentum(c10::nullopt), norms.push_back(opt);  // a plain mean over batches
    }
    net->train();
    torch::NoGradGuard no_grad;
    settle_reader->start_epoch(epoch);
    dataset::Batch b;
    for (int n = 0; n < o.batch_norm_batches && settle_reader->next(b); ++n) {
      if (b.size == 0) continue;
      HopsInput in = to_input(b);
      in.keypoints_of = keypoints_of;
      net->forward(in);
      const std::vector<int64_t> with = object_samples(b.category);
      if (!with.empty()) {
        const auto [cats, ids] = meshes_of(b, with);
        net->encode_voxels(voxels.batch(cats, ids));
      }
    }
    for (auto* opt : norms) opt->momentum(0.1);
  };
  // The checkpoint, the optimizer's state and the metrics log, each written atomically.
  const auto write_model = [&](int epoch) {
    save_checkpoint(ckpt, net, categories, epoch);
    core::write_file_atomic(opt_file, torch_bytes(adam));
    core::write_file_atomic(log_file, at.log);
  };
  HopsTrainSummary summary;
  std::size_t samples = 0;
  double seconds = 0;
  for (int epoch = at.epoch; epoch < o.epochs; ++epoch) {
    const double rate =
        o.cosine_rate ? cosine_learning_rate(o.learning_rate, epoch, o.epochs) : o.learning_rate;
    for (auto& group : adam.param_groups())
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(rate);
    const auto t0 = std::chrono::steady_clock::now();
    seed_epoch(o.seed, "hops", epoch, o.dist.rank);
    const double train_loss = run(train, epoch, true, &samples, nullptr);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary.epochs_run++;
    summary.last_train_loss = train_loss;
    if (!parallel.lead()) continue;  // rank 0 validates and writes
    settle_batch_norm(epoch);
    Validation v;
    const double val_loss =
        val ? run(*val, 0, false, nullptr, &v) : std::numeric_limits<double>::quiet_NaN();
    at.train.push_back(train_loss);
    at.val.push_back(val_loss);
    nlohmann::json entry = {{"epoch", epoch}, {"lr", rate}, {"train_loss", train_loss}};
    entry["val_loss"] = std::isfinite(val_loss) ? nlohmann::json(val_loss) : nlohmann::json();
    if (v.hands) {
      entry["val_hand_position_mm"] = v.hand_mm / v.hands;
      entry["val_joint_mae_deg"] = v.joints_deg / v.hands;
    }
    if (v.objects) {
      entry["val_object_position_mm"] = v.object_mm / v.objects;
      entry["val_object_orientation_deg"] = v.object_deg / v.objects;
    }
    at.log += entry.dump() + "\n";
    write_model(epoch);
    core::write_curves_png(o.out / "training.png", at.train, at.val);
    spdlog::info("epoch {}: train loss {:.4f}, {} ({})", epoch, train_loss,
                 validation_text(val_loss), entry.dump());
    summary.last_val_loss = val_loss;
  }
  if (o.epochs == 0 && !at.resumed && parallel.lead()) {
    // The --init weights as they are (averaged models): only their batch-norm statistics are
    // re-estimated, which averaging leaves stale. Epoch -1, so that --resume trains from 0.
    settle_batch_norm(0);
    write_model(-1);
    spdlog::info("no training: {} written with the --init weights", ckpt.string());
  }
  summary.samples_per_second = seconds > 0 ? samples / seconds : 0;
  return summary;
}

}  // namespace tograsp::nets
