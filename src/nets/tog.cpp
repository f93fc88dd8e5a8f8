#include "tograsp/nets/tog.hpp"

#include <spdlog/spdlog.h>
#include <torch/torch.h>
#include <limits>

#include <algorithm>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "checkpoint.hpp"
#include "distributed.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/rng.hpp"

namespace tograsp::nets {

namespace fs = std::filesystem;
namespace nn = torch::nn;
using core::InputError;

namespace {

// Format 2: g carries the grid's side (kGraspFeatures 11).
constexpr int kTogFormat = 2, kGrid = 50;

// 50^3 -> conv 5 stride 2 -> 25^3 x 16 -> conv 3 stride 2 -> 13^3 x 32 -> max-pool 2 -> 6^3 x 32.
constexpr int kFlat = 32 * 6 * 6 * 6;

// The local view of TOG-S (`--local-crop`): the grid sampled at points fixed in the gripper
// frame, spanning the closing stroke and the fingers' length, so that what lies between the
// fingers is read where the grasp is, not inferred from a global code plus a position.
constexpr int kCropX = 16, kCropY = 4, kCropZ = 8, kCropHidden = 128;

// kCropX * kCropY * kCropZ points (metres, gripper frame: x closing, y along the pads, z
// approach), x fastest: from the outer faces of the open fingers, a finger width either side
// of the pads, from behind the palm's face to past the fingertips.
torch::Tensor crop_points(const grasp::Gripper& g) {
  // The fingertips reach pad_depth / 2 beyond the TCP (grasp::Gripper::boxes).
  const double hx = g.max_opening / 2 + g.finger_thickness, hy = g.finger_width,
               z1 = g.pad_depth / 2 + 0.015, z0 = z1 - g.finger_length - 0.03;
  auto p = torch::empty({kCropZ, kCropY, kCropX, 3}, torch::kFloat32);
  auto a = p.accessor<float, 4>();
  const auto at = [](double lo, double hi, int k, int n) { return lo + (hi - lo) * (k + 0.5) / n; };
  for (int z = 0; z < kCropZ; ++z)
    for (int y = 0; y < kCropY; ++y)
      for (int x = 0; x < kCropX; ++x) {
        a[z][y][x][0] = static_cast<float>(at(-hx, hx, x, kCropX));
        a[z][y][x][1] = static_cast<float>(at(-hy, hy, y, kCropY));
        a[z][y][x][2] = static_cast<float>(at(z0, z1, z, kCropZ));
      }
  return p.reshape({-1, 3});
}

// The local view of each grasp (M x K occupancies in [0, 1]): grid row[i] of `grids`
// (B x 1 x 50^3, contiguous) sampled trilinearly, 0 outside, at `crop_at` (crop_points) placed
// by g's gripper pose (grasp::gripper_pose). A plain loop: the values are inputs, not
// differentiated, and LibTorch's grid_sample spent most of its time allocating M x K x 3
// coordinates (4 000 grasps/s scored against 127 000 here, bench_tog). g is read back as
// grasp_features wrote it.
torch::Tensor sample_crop(const torch::Tensor& grids, const torch::Tensor& row,
                          const torch::Tensor& g, const torch::Tensor& crop_at) {
  const int64_t m = g.size(0), k = crop_at.size(0);
  auto values = torch::empty({m, k});
  const auto gc = g.contiguous(), rc = row.contiguous(), cc = crop_at.contiguous(),
             grids_c = grids.contiguous();
  const float* gp = gc.data_ptr<float>();
  const float* cp = cc.data_ptr<float>();
  const float* grid0 = grids_c.data_ptr<float>();
  const int64_t* rp = rc.data_ptr<int64_t>();
  float* out = values.data_ptr<float>();
  at::parallel_for(0, m, 64, [&](int64_t lo, int64_t hi) {
    for (int64_t i = lo; i < hi; ++i) {
      const float* f = gp + i * kGraspFeatures;
      const Eigen::Vector3d n(f[3], f[4], f[5]);
      grasp::SurfaceGrasp s;
      s.normal = n.normalized(), s.roll = std::atan2(f[7], f[6]);
      // The pose in the grid's voxel units: p in [-1, 1] -> voxels, metres -> voxels.
      const double side = f[10] / 10, to_voxels = kGrid / side;
      s.point = (Eigen::Vector3d(f[0], f[1], f[2]) + Eigen::Vector3d::Ones()) * (kGrid / 2.0) +
                Eigen::Vector3d::Constant(-0.5);
      s.offset = f[8] * (kGrid / 2.0);
      const geometry::Pose T = grasp::gripper_pose(s);
      const Eigen::Matrix3d R = T.linear() * to_voxels;
      const float* grid = grid0 + rp[i] * kGrid * kGrid * kGrid;
      const auto at = [&](int x, int y, int z) -> float {
        if (x < 0 || y < 0 || z < 0 || x >= kGrid || y >= kGrid || z >= kGrid) return 0.f;
        return grid[(x * kGrid + y) * kGrid + z];
      };
      for (int64_t j = 0; j < k; ++j) {
        const Eigen::Vector3d u =
            T.translation() + R * Eigen::Vector3d(cp[3 * j], cp[3 * j + 1], cp[3 * j + 2]);
        const int x = static_cast<int>(std::floor(u.x())), y = static_cast<int>(std::floor(u.y())),
                  z = static_cast<int>(std::floor(u.z()));
        const float fx = static_cast<float>(u.x() - x), fy = static_cast<float>(u.y() - y),
                    fz = static_cast<float>(u.z() - z);
        const auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
        float c[8];  // corner (dx, dy, dz) at dx + 2 dy + 4 dz
        constexpr int kLast = kGrid - 1;
        if (x >= 0 && y >= 0 && z >= 0 && x < kLast && y < kLast && z < kLast) {
          const float* q = grid + (x * kGrid + y) * kGrid + z;  // all eight inside
          for (int d = 0; d < 8; ++d)
            c[d] = q[(d & 1) * kGrid * kGrid + (d >> 1 & 1) * kGrid + (d >> 2)];
        } else {
          for (int d = 0; d < 8; ++d) c[d] = at(x + (d & 1), y + (d >> 1 & 1), z + (d >> 2));
        }
        out[i * k + j] = lerp(lerp(lerp(c[0], c[1], fx), lerp(c[2], c[3], fx), fy),
                              lerp(lerp(c[4], c[5], fx), lerp(c[6], c[7], fx), fy), fz);
      }
    }
  });
  return values;
}

struct TogNetImpl : nn::Module {
  // `crop`: crop_points of the gripper, or undefined for no local view.
  TogNetImpl(int tasks, bool size_input = true, torch::Tensor crop = {}) : tasks(tasks) {
    // Multiplies g: all ones, or the grid's side zeroed (the size ablation). A buffer, so that
    // the checkpoint carries it.
    auto mask = torch::ones({1, kGraspFeatures});
    if (!size_input) mask[0][kGraspFeatures - 1] = 0;
    feature_mask = register_buffer("feature_mask", mask);
    conv1 = register_module("conv1", nn::Conv3d(nn::Conv3dOptions(1, 16, 5).stride(2).padding(2)));
    conv2 = register_module("conv2", nn::Conv3d(nn::Conv3dOptions(16, 32, 3).stride(2).padding(1)));
    grid_fc = register_module("grid_fc", nn::Linear(kFlat, 256));
    grasp_fc = register_module(
        "grasp_fc", nn::Linear(nn::LinearOptions(kGraspFeatures + tasks, 256).bias(false)));
    if (crop.defined()) {
      crop_at = register_buffer("crop_points", crop);
      crop_fc1 = register_module("crop_fc1", nn::Linear(crop.size(0), kCropHidden));
      crop_fc2 =
          register_module("crop_fc2", nn::Linear(nn::LinearOptions(kCropHidden, 256).bias(false)));
    }
    out = register_module("out", nn::Linear(256, 1));
  }
  // N x 1 x 50^3 -> N x 256: the grid's term of the first fully connected layer.
  torch::Tensor encode(const torch::Tensor& grid) {
    auto x = torch::relu(conv1->forward(grid));
    x = torch::max_pool3d(torch::relu(conv2->forward(x)), 2);
    return grid_fc->forward(x.flatten(1));
  }
  // Logits of grasps (M x kGraspFeatures, tasks one-hot appended inside) on encoded grids
  // (M x 256, one row per grasp); the local view reads grid row[i] of `grids`.
  torch::Tensor head(const torch::Tensor& encoded, const torch::Tensor& g,
                     const torch::Tensor& task, const torch::Tensor& grids,
                     const torch::Tensor& row) {
    auto in = g * feature_mask;
    if (tasks > 0) in = torch::cat({in, torch::one_hot(task, tasks).to(torch::kFloat32)}, 1);
    auto hidden = encoded + grasp_fc->forward(in);
    if (crop_fc1)
      hidden = hidden + crop_fc2->forward(
                            torch::relu(crop_fc1->forward(sample_crop(grids, row, g, crop_at))));
    return out->forward(torch::relu(hidden)).squeeze(1);
  }
  int tasks;
  torch::Tensor feature_mask, crop_at;
  nn::Conv3d conv1{nullptr}, conv2{nullptr};
  nn::Linear grid_fc{nullptr}, grasp_fc{nullptr}, crop_fc1{nullptr}, crop_fc2{nullptr},
      out{nullptr};
};
TORCH_MODULE(TogNet);

torch::Tensor grid_tensor(const geometry::VoxelGrid& g) {
  if (g.n() != kGrid) throw InputError("voxel grid", std::to_string(g.n()) + "^3", "a 50^3 grid");
  auto t = torch::empty({1, kGrid, kGrid, kGrid}, torch::kFloat32);
  float* p = t.data_ptr<float>();
  for (std::size_t k = 0; k < g.occupancy.size(); ++k) p[k] = g.occupancy[k];
  return t;
}

torch::Tensor drop(const torch::Tensor& x, double rate) {
  return x * (torch::rand_like(x) >= rate).to(torch::kFloat32);
}

const char* kind_name(TogKind k) {
  return k == TogKind::kTask ? "tog-t" : "tog-s";
}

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

GraspFeatures grasp_features(const grasp::SurfaceGrasp& g, const geometry::GridFrame& f) {
  const double side = f.n * f.voxel_size;
  const Eigen::Vector3d p = (g.point - f.origin) / side * 2 - Eigen::Vector3d::Ones();
  return {static_cast<float>(p.x()),
          static_cast<float>(p.y()),
          static_cast<float>(p.z()),
          static_cast<float>(g.normal.x()),
          static_cast<float>(g.normal.y()),
          static_cast<float>(g.normal.z()),
          static_cast<float>(std::cos(g.roll)),
          static_cast<float>(std::sin(g.roll)),
          static_cast<float>(g.offset / side * 2),
          static_cast<float>(g.offset * 10),
          static_cast<float>(side * 10)};
}

LocalView local_view(const geometry::VoxelGrid& grid, const GraspFeatures& g,
                     const grasp::Gripper& gripper) {
  const auto points = crop_points(gripper);
  const auto v =
      sample_crop(grid_tensor(grid).unsqueeze(0), torch::zeros({1}, torch::kLong),
                  torch::tensor(std::vector<float>(g.begin(), g.end())).unsqueeze(0), points)
          .contiguous();
  LocalView out;
  const auto a = points.accessor<float, 2>();
  for (int64_t k = 0; k < points.size(0); ++k) out.points.emplace_back(a[k][0], a[k][1], a[k][2]);
  out.values.assign(v.data_ptr<float>(), v.data_ptr<float>() + v.numel());
  return out;
}

std::vector<float> drop_voxels(const std::vector<float>& occupancy, double rate,
                               std::uint64_t seed) {
  torch::manual_seed(seed);
  auto t = torch::from_blob(const_cast<float*>(occupancy.data()),
                            {static_cast<int64_t>(occupancy.size())}, torch::kFloat32);
  const auto d = drop(t, rate).contiguous();
  return {d.data_ptr<float>(), d.data_ptr<float>() + d.numel()};
}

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

namespace {
double positive_weight_of(const nlohmann::json& meta, const fs::path& file) {
  const auto& w = meta.value("positive_weight", nlohmann::json(1.0));
  if (!w.is_number() || !(w.get<double>() >= 1))
    throw InputError(file.string() + ".json", "positive_weight",
                     "a weight of at least 1" + std::string(kModelHint));
  return w.get<double>();
}
}  // namespace

double tog_positive_weight(const fs::path& dir) {
  const fs::path file = dir / "tog.pt";
  return positive_weight_of(read_checkpoint_meta(file, "tog-s", kTogFormat, "TOG-S"), file);
}

struct TogModel::Impl {
  TogNet net{nullptr};
  TogKind kind = TogKind::kTask;
  std::vector<std::string> tasks;
  nlohmann::json category_tasks, gripper;
  double positive_weight = 1;
};

TogModel::TogModel(const fs::path& dir) : impl_(std::make_unique<Impl>()) {
  const fs::path file = dir / "tog.pt";
  if (!fs::exists(file))
    throw InputError(file.string(), "", std::string("a TOG-T or TOG-S checkpoint") + kModelHint);
  nlohmann::json meta;
  try {
    meta = read_checkpoint_meta(file, "tog-t", kTogFormat, "TOG-T");
  } catch (const InputError&) {
    meta = read_checkpoint_meta(file, "tog-s", kTogFormat, "TOG-T or TOG-S");
  }
  impl_->kind = meta.at("network") == "tog-t" ? TogKind::kTask : TogKind::kStability;
  impl_->tasks = meta.at("tasks").get<std::vector<std::string>>();
  impl_->category_tasks = meta.at("category_tasks");
  impl_->gripper = meta.value("gripper", nlohmann::json());
  impl_->positive_weight = positive_weight_of(meta, file);
  // The crop points are a buffer: the builtin gripper's here, the checkpoint's after loading.
  impl_->net = TogNet(
      impl_->kind == TogKind::kTask ? static_cast<int>(impl_->tasks.size()) : 0, true,
      meta.value("local_crop", false) ? crop_points(grasp::Gripper::builtin()) : torch::Tensor());
  try {
    torch::load(impl_->net, file.string());
  } catch (const c10::Error&) {
    throw InputError(file.string(), "weights",
                     std::string("weights that fit the network") + kModelHint);
  }
  impl_->net->eval();
}

TogModel::~TogModel() = default;

TogKind TogModel::kind() const {
  return impl_->kind;
}

const std::vector<std::string>& TogModel::tasks() const {
  return impl_->tasks;
}

const nlohmann::json& TogModel::gripper() const {
  return impl_->gripper;
}

double TogModel::positive_weight() const {
  return impl_->positive_weight;
}

float prior_corrected(float p, double positive_weight) {
  return p >= 1 ? 1.0f : static_cast<float>(p / (p + positive_weight * (1 - p)));
}

int TogModel::task_index(const std::string& category, const std::string& task) const {
  const auto& ct = impl_->category_tasks;
  if (!ct.contains(category)) {
    throw InputError(
        "model", "category '" + category + "'",
        "one of the model's categories " + ct.dump() + " (a checkpoint for another category set?)");
  }
  const auto list = ct.at(category).get<std::vector<std::string>>();
  if (std::find(list.begin(), list.end(), task) == list.end())
    throw InputError("--task", "'" + task + "'",
                     "a task of " + category + ": " + ct.at(category).dump());
  return static_cast<int>(std::find(impl_->tasks.begin(), impl_->tasks.end(), task) -
                          impl_->tasks.begin());
}

TogModel::Features TogModel::encode(const geometry::VoxelGrid& grid) const {
  torch::NoGradGuard no_grad;
  const auto t = grid_tensor(grid);
  const auto e = impl_->net->encode(t.unsqueeze(0)).contiguous();
  Features f{std::vector<float>(e.data_ptr<float>(), e.data_ptr<float>() + e.numel()), {}};
  if (impl_->net->crop_fc1) f.grid.assign(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
  return f;
}

std::vector<float> TogModel::score(const Features& f, const std::vector<GraspFeatures>& grasps,
                                   int task) const {
  torch::NoGradGuard no_grad;
  std::vector<float> out;
  out.reserve(grasps.size());
  const auto encoded =
      torch::from_blob(const_cast<float*>(f.values.data()), {1, 256}, torch::kFloat32);
  const bool local = static_cast<bool>(impl_->net->crop_fc1);
  if (local && f.grid.size() != static_cast<std::size_t>(kGrid * kGrid * kGrid))
    throw InputError("TOG-S features", "grid",
                     "the occupancy encode() returns (this TOG-S reads it between the fingers)");
  const auto grid = local ? torch::from_blob(const_cast<float*>(f.grid.data()),
                                             {1, 1, kGrid, kGrid, kGrid}, torch::kFloat32)
                          : torch::Tensor();
  constexpr std::size_t kBatch = 8192;
  for (std::size_t first = 0; first < grasps.size(); first += kBatch) {
    const int64_t n = static_cast<int64_t>(std::min(kBatch, grasps.size() - first));
    const auto g = torch::from_blob(const_cast<GraspFeatures*>(grasps.data() + first),
                                    {n, kGraspFeatures}, torch::kFloat32);
    const auto t = torch::full({n}, std::max(0, task), torch::kLong);
    const auto p = torch::sigmoid(impl_->net->head(encoded.expand({n, 256}), g, t, grid,
                                                   torch::zeros({n}, torch::kLong)))
                       .contiguous();
    out.insert(out.end(), p.data_ptr<float>(), p.data_ptr<float>() + n);
  }
  return out;
}

std::vector<float> TogModel::forward(const geometry::VoxelGrid& grid,
                                     const std::vector<GraspFeatures>& grasps, int task) const {
  torch::NoGradGuard no_grad;
  const int64_t n = static_cast<int64_t>(grasps.size());
  const auto one = grid_tensor(grid).unsqueeze(0);
  const auto grids = one.expand({n, 1, kGrid, kGrid, kGrid});
  const auto g = torch::from_blob(const_cast<GraspFeatures*>(grasps.data()), {n, kGraspFeatures},
                                  torch::kFloat32);
  const auto p = torch::sigmoid(impl_->net->head(impl_->net->encode(grids.contiguous()), g,
                                                 torch::full({n}, std::max(0, task), torch::kLong),
                                                 one, torch::zeros({n}, torch::kLong)))
                     .contiguous();
  return {p.data_ptr<float>(), p.data_ptr<float>() + n};
}

TogMetrics evaluate_tog(const TogModel& model, const TogData& d) {
  TogMetrics m;
  std::vector<std::pair<float, float>> scored;  // probability, label
  for (std::size_t o = 0; o < d.grids.size(); ++o) {
    const auto features = model.encode(d.grids[o]);
    std::map<int, std::vector<std::size_t>> by_task;
    for (std::size_t i = 0; i < d.samples.size(); ++i)
      if (d.samples[i].object == static_cast<int>(o)) by_task[d.samples[i].task].push_back(i);
    for (const auto& [task, idx] : by_task) {
      std::vector<GraspFeatures> g;
      for (const auto i : idx) g.push_back(d.samples[i].g);
      const auto p = model.score(features, g, task);
      std::size_t best = 0;
      bool any = false;
      for (std::size_t k = 0; k < idx.size(); ++k) {
        scored.push_back({p[k], d.samples[idx[k]].label});
        if (p[k] > p[best]) best = k;
        any = any || d.samples[idx[k]].label > 0.5f;
      }
      ++m.groups, m.groups_with_positive += any;
      m.top_positive += d.samples[idx[best]].label > 0.5f;
    }
  }
  m.samples = static_cast<int>(scored.size());
  if (scored.empty()) return m;
  int right = 0;
  for (const auto& [p, y] : scored) right += (p >= 0.5f) == (y > 0.5f), m.positives += y > 0.5f;
  m.accuracy = static_cast<double>(right) / m.samples;
  // AP: precision averaged at each positive, by decreasing probability; AUC: the share of
  // (positive, negative) pairs ordered right, ties half.
  std::sort(scored.begin(), scored.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  double tp = 0, ap = 0;
  for (std::size_t i = 0; i < scored.size(); ++i) {
    if (scored[i].second > 0.5f) {
      ++tp;
      ap += tp / (i + 1);
    }
  }
  m.average_precision = m.positives ? ap / m.positives : 0;
  const int negatives = m.samples - m.positives;
  if (m.positives && negatives) {
    double pairs = 0, seen_neg = 0;
    // Walking down: each positive ranks above the negatives not yet seen.
    for (std::size_t i = 0; i < scored.size();) {
      std::size_t j = i;
      double pos = 0, neg = 0;
      while (j < scored.size() && scored[j].first == scored[i].first) {
        (scored[j].second > 0.5f ? pos : neg) += 1;
        ++j;
      }
      pairs += pos * (negatives - seen_neg - neg) + 0.5 * pos * neg;
      seen_neg += neg;
      i = j;
    }
    m.auc = pairs / (static_cast<double>(m.positives) * negatives);
  }
  return m;
}

}  // namespace tograsp::nets
