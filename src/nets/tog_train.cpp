#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "checkpoint.hpp"
#include "distributed.hpp"
#include "tog_net.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/rng.hpp"

namespace tograsp::nets {

namespace fs = std::filesystem;
using core::InputError;

namespace {

// The batch of samples[first, last) of `order`: each object's grid once (`grids`), the row of
// each sample's grid (`row`), grasps, tasks, labels.
struct Batch {
  torch::Tensor grids, row, g, task, label;
};
Batch make_batch(const TogData& d, const std::vector<torch::Tensor>& grids,
                 const std::vector<int64_t>& order, std::size_t first, std::size_t last) {
  const int64_t n = static_cast<int64_t>(last - first);
  std::map<int, int64_t> rows;
  for (std::size_t i = first; i < last; ++i)
    rows.emplace(d.samples[static_cast<std::size_t>(order[i])].object, 0);
  Batch b{torch::empty({static_cast<int64_t>(rows.size()), 1, kGrid, kGrid, kGrid}),
          torch::empty({n}, torch::kLong), torch::empty({n, kGraspFeatures}),
          torch::empty({n}, torch::kLong), torch::empty({n})};
  int64_t next = 0;
  for (auto& [object, row] : rows) {
    row = next++;
    b.grids[row].copy_(grids[static_cast<std::size_t>(object)]);
  }
  for (int64_t i = 0; i < n; ++i) {
    const auto& s = d.samples[static_cast<std::size_t>(order[first + i])];
    b.row[i] = rows.at(s.object);
    std::copy(s.g.begin(), s.g.end(), b.g[i].data_ptr<float>());
    b.task[i] = std::max(0, s.task);
    b.label[i] = s.label;
  }
  return b;
}

// An epoch's order: each object's samples shuffled and cut into runs of `per_object`, the runs
// shuffled, so that a batch holds few objects with many grasps each.
std::vector<int64_t> grouped_order(const TogData& d, int per_object, core::Rng& rng) {
  std::vector<std::vector<int64_t>> by_object(d.grids.size());
  for (std::size_t i = 0; i < d.samples.size(); ++i)
    by_object[static_cast<std::size_t>(d.samples[i].object)].push_back(static_cast<int64_t>(i));
  std::vector<std::vector<int64_t>> runs;
  for (auto& v : by_object) {
    rng.shuffle(v);
    for (std::size_t k = 0; k < v.size(); k += static_cast<std::size_t>(per_object))
      runs.emplace_back(v.begin() + static_cast<std::ptrdiff_t>(k),
                        v.begin() + static_cast<std::ptrdiff_t>(std::min(
                                        v.size(), k + static_cast<std::size_t>(per_object))));
  }
  rng.shuffle(runs);
  std::vector<int64_t> order;
  order.reserve(d.samples.size());
  for (const auto& r : runs) order.insert(order.end(), r.begin(), r.end());
  return order;
}

}  // namespace

TogTrainSummary train_tog(
    TogKind kind, const TogData& train, const TogData* val, const std::vector<std::string>& tasks,
    const std::vector<std::pair<std::string, std::vector<std::string>>>& category_tasks,
    const TogTrainOptions& o) {
  if (train.samples.empty()) throw InputError("training data", "samples", "at least one");
  if (o.epochs < 1) throw InputError("--epochs", std::to_string(o.epochs), "at least 1");
  if (!(o.learning_rate > 0))
    throw InputError("--lr", std::to_string(o.learning_rate), "a positive rate");
  if (o.grasps_per_object < 1)
    throw InputError("--grasps-per-object", std::to_string(o.grasps_per_object), "at least 1");
  if (!(o.voxel_dropout >= 0 && o.voxel_dropout < 1))
    throw InputError("--voxel-dropout", std::to_string(o.voxel_dropout), "0 <= rate < 1");
  o.dist.check();
  nlohmann::json cats = nlohmann::json::object();
  for (const auto& [c, t] : category_tasks) cats[c] = t;
  nlohmann::json meta_base = {{"format", kTogFormat}, {"network", kind_name(kind)},
                              {"tasks", tasks},       {"category_tasks", cats},
                              {"balance", o.balance}, {"size_input", o.size_input}};
  if (!o.gripper.is_null()) meta_base["gripper"] = o.gripper;
  if (o.local_crop) {
    if (kind != TogKind::kStability)
      throw InputError("--local-crop", "TOG-T", "TOG-S (the crop is the gripper's)");
    meta_base["local_crop"] = true;
  }
  // Stable grasps are rare among random candidates: without a weight the network learns to
  // call everything unstable, and nothing passes the paper's 0.5 threshold. The weight is kept
  // so that the outputs can be turned back into probabilities (TogModel::positive_weight).
  double positives = 0;
  for (const auto& x : train.samples) positives += x.label > 0.5f;
  const double weight = o.balance && positives > 0
                            ? std::clamp((train.samples.size() - positives) / positives, 1.0, 20.0)
                            : 1.0;
  spdlog::info("{} training samples, {:.0f} positive; positive weight {:.2f}", train.samples.size(),
               positives, weight);
  meta_base["positive_weight"] = weight;
  const fs::path ckpt = o.out / "tog.pt", opt_file = o.out / "tog.optimizer.pt",
                 log_file = o.out / "metrics.jsonl";
  TogNet net =
      seeded<TogNet>(o.seed, kind == TogKind::kTask ? static_cast<int>(tasks.size()) : 0,
                     o.size_input, o.local_crop ? crop_points(*o.local_crop) : torch::Tensor());
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(o.learning_rate));
  TrainingStart at = start_training(ckpt, opt_file, log_file, o.resume, adam, [&] {
    auto meta = read_checkpoint_meta(ckpt, kind_name(kind), kTogFormat, kind_name(kind));
    const int epoch = meta.value("epoch", 0);
    meta.erase("epoch");
    // The weight follows from the data: checkpoints made before it was recorded resume too.
    if (!meta.contains("positive_weight")) meta["positive_weight"] = meta_base["positive_weight"];
    if (meta != meta_base)
      throw InputError(ckpt.string() + ".json", "tasks",
                       "the tasks of this run: " + meta_base.dump());
    torch::load(net, ckpt.string());
    return epoch;
  });
  core::make_directories(o.out);
  auto tensors = [](const TogData& d) {
    std::vector<torch::Tensor> t;
    for (const auto& g : d.grids) t.push_back(grid_tensor(g));
    return t;
  };
  const auto train_grids = tensors(train);
  const auto val_grids = val ? tensors(*val) : std::vector<torch::Tensor>{};
  if (!val || val->samples.empty())
    spdlog::warn("{}: no validation samples: no validation loss (give the val split its grasps)",
                 o.out.string());
  const auto loss_of = [&](const Batch& b, bool learn) {
    const auto grids = learn && o.voxel_dropout > 0 ? drop(b.grids, o.voxel_dropout) : b.grids;
    return torch::nn::functional::binary_cross_entropy_with_logits(
        net->head(net->encode(grids).index_select(0, b.row), b.g, b.task, grids, b.row), b.label,
        torch::nn::functional::BinaryCrossEntropyWithLogitsFuncOptions().pos_weight(
            torch::tensor({static_cast<float>(weight)})));
  };
  DataParallel parallel(o.dist, net->parameters(), adam);
  TogTrainSummary summary;
  double seconds = 0;
  std::size_t seen = 0;
  for (int epoch = at.epoch; epoch < o.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    net->train();
    seed_epoch(o.seed, "tog", epoch, o.dist.rank);
    // The same order on every rank, from the seed alone (not LibTorch's global generator).
    core::Rng rng = core::Rng(o.seed).derive("tog/epoch/" + std::to_string(epoch));
    const std::vector<int64_t> order = grouped_order(train, o.grasps_per_object, rng);
    double sum = 0;
    int batches = 0;
    for (std::size_t first = 0; first < order.size(); first += o.batch_size) {
      const std::size_t n = std::min(order.size() - first, static_cast<std::size_t>(o.batch_size));
      sum += parallel.batch_step(n, [&](std::size_t lo, std::size_t hi) {
        return loss_of(make_batch(train, train_grids, order, first + lo, first + hi), true);
      });
      ++batches;
      seen += n;
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double train_loss = sum / std::max(1, batches);
    double val_loss = std::numeric_limits<double>::quiet_NaN();
    summary.epochs_run++;
    summary.last_train_loss = train_loss;
    if (!parallel.lead()) continue;  // rank 0 evaluates and writes
    if (val && !val->samples.empty()) {
      torch::NoGradGuard no_grad;
      net->eval();
      std::vector<int64_t> all(val->samples.size());
      std::iota(all.begin(), all.end(), 0);
      double vs = 0;
      int vb = 0;
      for (std::size_t first = 0; first < all.size(); first += 256, ++vb)
        vs += loss_of(make_batch(*val, val_grids, all, first, std::min(all.size(), first + 256)),
                      false)
                  .item<double>();
      val_loss = vs / std::max(1, vb);
    }
    nlohmann::json meta = meta_base;
    meta["epoch"] = epoch;
    end_epoch(o.out, ckpt, opt_file, meta, epoch, train_loss, val_loss, at.log, at.train, at.val,
              torch_bytes(net), torch_bytes(adam));
    summary.last_val_loss = val_loss;
  }
  summary.samples_per_second = seconds > 0 ? seen / seconds : 0;
  return summary;
}

}  // namespace tograsp::nets
