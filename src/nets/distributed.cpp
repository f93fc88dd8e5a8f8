#include "distributed.hpp"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>

#include "tograsp/core/error.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/rng.hpp"

namespace tograsp::nets {

using core::InputError;

namespace {

std::pair<std::string, int> host_port(const std::string& store, const std::string& where) {
  const auto colon = store.rfind(':');
  int port = -1;
  try {
    if (colon != std::string::npos) port = std::stoi(store.substr(colon + 1));
  } catch (const std::exception&) {
    port = -1;
  }
  if (colon == std::string::npos || colon == 0 || port < 1 || port > 65535)
    throw InputError(where, store, "host:port with a port in 1-65535");
  return {store.substr(0, colon), port};
}

int env_int(const char* name) {
  const char* v = std::getenv(name);
  try {
    std::size_t used = 0;
    const int x = std::stoi(v ? v : "", &used);
    if (used == std::string(v).size()) return x;
  } catch (const std::exception&) {
  }
  throw InputError(name, v ? v : "(unset)", "an integer");
}

}  // namespace

DistOptions DistOptions::from_env() {
  DistOptions d;
  if (!std::getenv("WORLD_SIZE")) return d;
  d.world = env_int("WORLD_SIZE");
  d.rank = env_int("RANK");
  const char* addr = std::getenv("MASTER_ADDR");
  d.store = std::string(addr ? addr : "127.0.0.1") + ":" + std::to_string(env_int("MASTER_PORT"));
  d.check();
  return d;
}

std::vector<std::pair<std::size_t, std::size_t>> DistOptions::shares(std::size_t n) const {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  const auto parts = static_cast<std::size_t>(world) * static_cast<std::size_t>(accumulate);
  for (int k = 0; k < accumulate; ++k)
    out.push_back(core::share(n, parts, static_cast<std::size_t>(rank * accumulate + k)));
  return out;
}

std::mutex& init_mutex() {
  static std::mutex m;
  return m;
}

void seed_epoch(std::uint64_t seed, const std::string& stage, int epoch, int rank) {
  torch::manual_seed(
      core::Rng(seed).derive(fmt::format("{}/torch/{}/{}", stage, epoch, rank)).next_u64());
}

void DistOptions::check() const {
  if (world < 1) throw InputError("--dist-world", std::to_string(world), "at least 1");
  if (accumulate < 1) throw InputError("--accumulate", std::to_string(accumulate), "at least 1");
  if (rank < 0 || rank >= world)
    throw InputError("--dist-rank", std::to_string(rank), "a rank in [0, world)");
  if (enabled()) host_port(store, "--dist-store");
}

struct ProcessGroup::Impl {
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

ProcessGroup::ProcessGroup(const DistOptions& o) : impl_(std::make_unique<Impl>()) {
  o.check();
  const auto [host, port] = host_port(o.store, "--dist-store");
  c10d::TCPStoreOptions so;
  so.port = static_cast<std::uint16_t>(port);
  so.isServer = o.rank == 0;
  so.numWorkers = o.world;
  so.timeout = std::chrono::minutes(10);  // the ranks of a Slurm job start within this
  try {
    impl_->store = c10::make_intrusive<c10d::TCPStore>(host, so);
    auto go = c10d::ProcessGroupGloo::Options::create();
    go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(host));
    go->timeout = std::chrono::minutes(30);  // the others wait while rank 0 validates
    impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, o.rank, o.world, go);
  } catch (const std::exception& e) {
    throw core::IoError("--dist-store " + o.store + ": cannot join the process group (" + e.what() +
                        ")");
  }
}

ProcessGroup::~ProcessGroup() = default;

void ProcessGroup::sum_gradients(const std::vector<torch::Tensor>& parameters) {
  // One flat buffer, one collective per step: every gradient (zeros where this rank has none)
  // and a flag per parameter, so that a gradient no rank has stays undefined, as in one process.
  std::vector<torch::Tensor> parts;
  for (const auto& p : parameters)
    parts.push_back(p.grad().defined() ? p.grad().reshape({-1}) : torch::zeros({p.numel()}));
  std::vector<float> flags;
  for (const auto& p : parameters) flags.push_back(p.grad().defined() ? 1.f : 0.f);
  parts.push_back(torch::tensor(flags));
  std::vector<torch::Tensor> io = {torch::cat(parts)};
  impl_->group->allreduce(io)->wait();
  const auto& flat = io.front();
  const float* any =
      flat.data_ptr<float>() + (flat.numel() - static_cast<int64_t>(parameters.size()));
  int64_t at = 0;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    auto p = parameters[i];
    const int64_t n = p.numel();
    if (any[i] > 0)
      p.mutable_grad() = flat.slice(0, at, at + n).view_as(p).clone();
    else
      p.mutable_grad() = torch::Tensor();
    at += n;
  }
}

void ProcessGroup::broadcast(const std::vector<torch::Tensor>& tensors) {
  torch::NoGradGuard no_grad;
  for (const auto& t : tensors) {
    std::vector<torch::Tensor> io = {t.detach()};
    impl_->group->broadcast(io)->wait();
  }
}

double ProcessGroup::sum(double value) {
  std::vector<torch::Tensor> io = {torch::tensor({value}, torch::kDouble)};
  impl_->group->allreduce(io)->wait();
  return io[0].item<double>();
}

DataParallel::DataParallel(const DistOptions& options, std::vector<torch::Tensor> parameters,
                           torch::optim::Optimizer& optimizer)
    : options_(options), parameters_(std::move(parameters)), optimizer_(optimizer) {
  if (!options_.enabled()) return;
  group_ = std::make_unique<ProcessGroup>(options_);
  group_->broadcast(parameters_);
}

void DataParallel::step() {
  if (group_) group_->sum_gradients(parameters_);
  optimizer_.step();
}

double DataParallel::batch_step(
    std::size_t n, const std::function<torch::Tensor(std::size_t, std::size_t)>& loss_of) {
  optimizer_.zero_grad();
  double loss = 0;
  for (const auto& [lo, hi] : options_.shares(n)) {
    if (hi == lo) continue;
    const auto l = loss_of(lo, hi) * (static_cast<double>(hi - lo) / static_cast<double>(n));
    l.backward();
    loss += l.item<double>();
  }
  step();
  return sum(loss);
}

double DataParallel::sum(double value) {
  return group_ ? group_->sum(value) : value;
}

}  // namespace tograsp::nets
