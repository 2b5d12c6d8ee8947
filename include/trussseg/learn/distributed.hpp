#pragma once
// Data-parallel training over processes and machines on libtorch's c10d: a TCPStore rendezvous at
// rank 0's address and a Gloo process group over TCP. Each rank trains on its own shard of the scans
// with the same weights; after each backward pass the gradients are averaged over the ranks (one
// flat all-reduce), so every rank takes the same optimiser step, the step a single process would
// take on the union of the ranks' batches. The c10d types stay in distributed.cpp.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <torch/nn/module.h>

namespace trussseg::learn {

struct GroupConfig {
  int world_size = 2;
  int rank = 0;
  std::string host = "127.0.0.1";  ///< where rank 0 listens
  int port = 29500;
  double timeout_s = 300;  ///< for the rendezvous and every collective
};

/// "HOST:PORT" of --master; throws InputError naming --master otherwise.
std::pair<std::string, int> parse_master(const std::string& text);

class ProcessGroup {
 public:
  /// Joins the group (rank 0 hosts the rendezvous). Throws InputError for a rank outside
  /// [0, world_size) and EnvironmentError naming --master when the group does not form in time.
  explicit ProcessGroup(const GroupConfig& config);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int rank() const { return config_.rank; }
  int size() const { return config_.world_size; }

  /// Every parameter's gradient becomes its mean over the ranks (a missing gradient counts as 0).
  void average_gradients(torch::nn::Module& net);
  /// Floating-point buffers (BatchNorm running statistics) become their mean over the ranks.
  void average_buffers(torch::nn::Module& net);
  /// Parameters and buffers take rank 0's values.
  void broadcast_state(torch::nn::Module& net);
  /// Element-wise sums over the ranks (losses, counts); the same result on every rank.
  std::vector<double> sum(const std::vector<double>& values);
  /// Rank 0 publishes the files `names` of its `dir` (a missing one as missing); every other rank
  /// writes them into its own `dir`. The state a resumed group starts from.
  void share_files(const std::filesystem::path& dir, const std::vector<std::string>& names);
  /// Rank 0 publishes `text`; each other rank throws InputError `what` when its own differs.
  void require_same(const std::string& key, const std::string& text, const std::string& what);

 private:
  struct Impl;
  GroupConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trussseg::learn
