#include "distributed.hpp"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <cstdlib>

#include "tograsp/core/error.hpp"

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

void DistOptions::check() const {
  if (world < 1) throw InputError("--dist-world", std::to_string(world), "at least 1");
  if (rank < 0 || rank >= world)
    throw InputError("--dist-rank", std::to_string(rank), "a rank in [0, world)");
  if (enabled()) host_port(store, "--dist-store");
}

struct ProcessGroup::Impl {
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

ProcessGroup::ProcessGroup(const DistOptions& o)
    : impl_(std::make_unique<Impl>()), rank_(o.rank), world_(o.world) {
  o.check();
  const auto [host, port] = host_port(o.store, "--dist-store");
  c10d::TCPStoreOptions so;
  so.port = static_cast<std::uint16_t>(port);
  so.isServer = o.rank == 0;
  so.numWorkers = o.world;
  so.timeout = std::chrono::seconds(120);
  try {
    impl_->store = c10::make_intrusive<c10d::TCPStore>(host, so);
    auto go = c10d::ProcessGroupGloo::Options::create();
    go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(host));
    go->timeout = std::chrono::seconds(120);
    impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, o.rank, o.world, go);
  } catch (const std::exception& e) {
    throw core::IoError("--dist-store " + o.store + ": cannot join the process group (" + e.what() +
                        ")");
  }
}

ProcessGroup::~ProcessGroup() = default;

void ProcessGroup::sum_gradients(const std::vector<torch::Tensor>& parameters) {
  std::vector<torch::Tensor> grads;
  for (const auto& p : parameters)
    if (p.grad().defined()) grads.push_back(p.grad());
  // One flat buffer: one collective per step instead of one per tensor.
  auto flat = torch::cat([&] {
    std::vector<torch::Tensor> v;
    for (const auto& g : grads) v.push_back(g.reshape({-1}));
    return v;
  }());
  std::vector<torch::Tensor> io = {flat};
  impl_->group->allreduce(io)->wait();
  int64_t at = 0;
  for (auto& g : grads) {
    const int64_t n = g.numel();
    g.copy_(flat.slice(0, at, at + n).view_as(g));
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

}  // namespace tograsp::nets
