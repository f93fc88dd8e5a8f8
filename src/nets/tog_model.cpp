#include <limits>
#include <nlohmann/json.hpp>

#include "checkpoint.hpp"
#include "tog_net.hpp"
#include "tograsp/core/error.hpp"

namespace tograsp::nets {

namespace fs = std::filesystem;
using core::InputError;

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
  m.reliability.assign(kReliabilityBins, {});
  for (const auto& [p, y] : scored) {
    const double q = prior_corrected(p, model.positive_weight());
    auto& b = m.reliability[static_cast<std::size_t>(
        std::min(kReliabilityBins - 1, static_cast<int>(q * kReliabilityBins)))];
    ++b.n, b.predicted += q, b.observed += y;
    if (p >= 0.5f) ++m.above_threshold, m.precision += y;
  }
  for (auto& b : m.reliability)
    if (b.n) b.predicted /= b.n, b.observed /= b.n;
  if (m.above_threshold) m.precision /= m.above_threshold;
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
