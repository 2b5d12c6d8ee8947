#include "trussseg/learn/batchnorm_stats.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <random>

#include "trussseg/learn/input.hpp"

namespace trussseg::learn {

void recompute_batchnorm_stats(SegmentationNet& net, const ModelSpec& spec, const std::vector<ScanData>& scans, int count,
                               const torch::Device& device, Precision precision) {
  std::vector<torch::nn::BatchNorm1dImpl*> norms;
  for (const auto& m : net.modules(/*include_self=*/false))
    if (auto* bn = dynamic_cast<torch::nn::BatchNorm1dImpl*>(m.get())) norms.push_back(bn);
  if (norms.empty() || scans.empty() || count <= 0) return;
  const std::size_t n = std::min(scans.size(), std::size_t(count));
  std::vector<c10::optional<double>> momentum;
  for (auto* bn : norms) {
    momentum.push_back(bn->options.momentum());
    bn->options.momentum(c10::nullopt);  // libtorch's cumulative average: pass k weighs 1 / k
    bn->reset_running_stats();
  }
  net.train();
  {
    torch::NoGradGuard no_grad;
    const PrecisionScope scope(precision);
    std::mt19937_64 rng(0);  // unused: no sampling, no augmentation
    for (std::size_t i = 0; i < n; ++i) {
      const ScanData& s = scans[i * scans.size() / n];
      BatchBuilder builder(spec.features, net.centred_input());
      builder.add(s, s.valid, {}, {}, rng);
      net.forward(builder.batch().to(device));
    }
  }
  for (std::size_t i = 0; i < norms.size(); ++i) norms[i]->options.momentum(momentum[i]);
  net.eval();
}

}  // namespace trussseg::learn
