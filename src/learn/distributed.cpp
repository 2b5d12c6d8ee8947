#include "trussseg/learn/distributed.hpp"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <torch/torch.h>

#include <cstdlib>
#include <fstream>
#include <iterator>

#include "trussseg/core/environment_error.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/io/atomic_file.hpp"

namespace trussseg::learn {

namespace fs = std::filesystem;

std::pair<std::string, int> parse_master(const std::string& text) {
  const auto colon = text.rfind(':');
  std::size_t used = 0;
  int port = 0;
  try {
    if (colon == std::string::npos || colon == 0) throw std::invalid_argument(text);
    port = std::stoi(text.substr(colon + 1), &used);
  } catch (const std::logic_error&) {
    throw InputError("--master " + text + ": must be HOST:PORT, e.g. 127.0.0.1:29500");
  }
  if (used != text.size() - colon - 1 || port < 1 || port > 65535)
    throw InputError("--master " + text + ": the port must be a number in [1, 65535]");
  return {text.substr(0, colon), port};
}

namespace {

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

// Loopback meetings stay on loopback; otherwise the interface GLOO_SOCKET_IFNAME names (as in
// PyTorch), else the address this machine's hostname resolves to.
std::shared_ptr<::gloo::transport::Device> gloo_device(const std::string& host) {
  if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname && *ifname)
    return c10d::ProcessGroupGloo::createDeviceForInterface(ifname);
  if (host == "localhost" || host.rfind("127.", 0) == 0) return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

// Tensors travel between ranks on the CPU: Gloo's TCP transport (a CUDA run's gradients take the
// same path; NCCL is not in Debian's CPU-only libtorch).
torch::Tensor flat_cpu(const std::vector<torch::Tensor>& parts) {
  std::vector<torch::Tensor> flat;
  for (const auto& t : parts) flat.push_back(t.detach().reshape(-1).to(torch::kCPU, torch::kFloat32));
  return torch::cat(flat).contiguous();
}

void unflatten_into(const torch::Tensor& flat, std::vector<torch::Tensor>& parts) {
  std::int64_t at = 0;
  for (auto& t : parts) {
    t.copy_(flat.slice(0, at, at + t.numel()).view(t.sizes()));
    at += t.numel();
  }
}

}  // namespace

struct ProcessGroup::Impl {
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> gloo;
  std::chrono::milliseconds timeout;

  // A collective that fails (a rank died, or hung past the timeout) stops this rank with one line.
  template <class F>
  auto guarded(int rank, const char* what, F&& f) {
    try {
      return f();
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw EnvironmentError("train: rank " + std::to_string(rank) + " lost the process group in " + what + " (" +
                             first_line(e.what()) + "); restart every rank with --resume");
    }
  }

  void allreduce(torch::Tensor& t) {
    std::vector<at::Tensor> v{t};
    c10d::AllreduceOptions opts;
    opts.timeout = timeout;
    gloo->allreduce(v, opts)->wait(timeout);
  }
};

ProcessGroup::ProcessGroup(const GroupConfig& config) : config_(config), impl_(std::make_unique<Impl>()) {
  if (config.world_size < 1) throw InputError("--world-size: must be at least 1");
  if (config.rank < 0 || config.rank >= config.world_size)
    throw InputError("--rank " + std::to_string(config.rank) + ": must be in [0, " + std::to_string(config.world_size) + ")");
  if (!(config.timeout_s > 0)) throw InputError("--dist-timeout: must be positive");
  impl_->timeout = std::chrono::milliseconds(std::int64_t(config.timeout_s * 1000));
  const std::string where = config.host + ":" + std::to_string(config.port);
  try {
    c10d::TCPStoreOptions opts;
    opts.port = std::uint16_t(config.port);
    opts.isServer = config.rank == 0;
    opts.numWorkers = std::size_t(config.world_size);
    opts.waitWorkers = true;
    opts.timeout = impl_->timeout;
    impl_->store = c10::make_intrusive<c10d::TCPStore>(config.host, opts);
    auto options = c10d::ProcessGroupGloo::Options::create(impl_->timeout);
    options->devices.push_back(gloo_device(config.host));
    impl_->gloo = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, config.rank, config.world_size, options);
  } catch (const std::exception& e) {
    throw EnvironmentError("--master " + where + ": rank " + std::to_string(config.rank) + " could not join the " +
                           std::to_string(config.world_size) + " ranks (" + first_line(e.what()) + ")");
  }
}

ProcessGroup::~ProcessGroup() = default;

void ProcessGroup::average_gradients(torch::nn::Module& net) {
  torch::NoGradGuard no_grad;
  auto params = net.parameters();
  std::vector<torch::Tensor> grads;
  // One flag per parameter: a gradient no rank has stays undefined, so Adam skips it as a single
  // process would.
  std::vector<float> has(params.size());
  for (std::size_t i = 0; i < params.size(); ++i) {
    const auto& g = params[i].grad();
    has[i] = g.defined() ? 1.f : 0.f;
    grads.push_back(g.defined() ? g : torch::zeros_like(params[i]));
  }
  grads.push_back(torch::tensor(has));
  torch::Tensor flat = flat_cpu(grads);
  impl_->guarded(rank(), "the gradient all-reduce", [&] { impl_->allreduce(flat); });
  const auto flags = flat.slice(0, flat.numel() - std::int64_t(params.size()));
  flat.div_(double(size()));
  std::int64_t at = 0;
  for (std::size_t i = 0; i < params.size(); ++i) {
    const std::int64_t n = params[i].numel();
    if (flags[std::int64_t(i)].item<float>() > 0) {
      if (!params[i].grad().defined()) params[i].mutable_grad() = torch::zeros_like(params[i]);
      params[i].mutable_grad().copy_(flat.slice(0, at, at + n).view(params[i].sizes()));
    }
    at += n;
  }
}

void ProcessGroup::average_buffers(torch::nn::Module& net) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> floats;
  for (auto& b : net.buffers())
    if (b.is_floating_point()) floats.push_back(b);
  if (floats.empty()) return;
  torch::Tensor flat = flat_cpu(floats);
  impl_->guarded(rank(), "the statistics all-reduce", [&] { impl_->allreduce(flat); });
  flat.div_(double(size()));
  unflatten_into(flat, floats);
}

void ProcessGroup::broadcast_state(torch::nn::Module& net) {
  torch::NoGradGuard no_grad;
  for (auto tensors : {net.parameters(), net.buffers()}) {
    for (auto& t : tensors) {
      std::vector<at::Tensor> v{t.detach().to(torch::kCPU).contiguous()};
      impl_->guarded(rank(), "the weights' broadcast", [&] { impl_->gloo->broadcast(v)->wait(impl_->timeout); });
      t.copy_(v[0]);
    }
  }
}

std::vector<double> ProcessGroup::sum(const std::vector<double>& values) {
  torch::Tensor t = torch::tensor(values, torch::kFloat64);
  impl_->guarded(rank(), "an all-reduce of the losses", [&] { impl_->allreduce(t); });
  return {t.data_ptr<double>(), t.data_ptr<double>() + t.numel()};
}

void ProcessGroup::share_files(const fs::path& dir, const std::vector<std::string>& names) {
  impl_->guarded(rank(), "sharing the run's state", [&] {
    for (const auto& name : names) {
      const std::string key = "file/" + name;
      if (rank() == 0) {
        std::ifstream in(dir / name, std::ios::binary);
        std::vector<std::uint8_t> bytes{std::uint8_t(in ? 1 : 0)};  // first byte: whether it exists
        bytes.insert(bytes.end(), std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        impl_->store->set(key, bytes);
      } else {
        const std::vector<std::uint8_t> bytes = impl_->store->get(key);
        fs::remove(dir / name);
        if (bytes.empty() || bytes[0] == 0) continue;
        write_file_atomically(dir / name, [&](std::ostream& out) {
          out.write(reinterpret_cast<const char*>(bytes.data() + 1), std::streamsize(bytes.size() - 1));
        });
      }
    }
  });
}

void ProcessGroup::require_same(const std::string& key, const std::string& text, const std::string& what) {
  std::vector<std::uint8_t> bytes(text.begin(), text.end());
  if (rank() == 0) {
    impl_->guarded(rank(), "comparing the ranks' options", [&] { impl_->store->set("same/" + key, bytes); });
    return;
  }
  const auto theirs = impl_->guarded(rank(), "comparing the ranks' options", [&] { return impl_->store->get("same/" + key); });
  if (theirs != bytes) throw InputError(what);
}

}  // namespace trussseg::learn
