// The caching CPU allocator (learn/cpu_allocator.hpp): size classes, bit-identical training with
// and without it, and the page faults it saves. Each test runs in a process of its own
// (gtest_discover_tests), so "before the install" is libtorch's own allocator.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <torch/torch.h>

#include <vector>

#include "trussseg/learn/cpu_allocator.hpp"
#include "voxel_net_fixtures.hpp"

using namespace trussseg::learn;
using namespace trussseg::learn::fixtures;

namespace {

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

/// Three Adam steps of a small MinkUNet on one scan from a fixed seed: the logits after them and
/// every parameter, flattened.
std::vector<torch::Tensor> short_training() {
  const ModelSpec spec = small_minkunet("VC");
  torch::manual_seed(4);
  auto net = make_model(spec);
  torch::optim::Adam optim(net->parameters(), torch::optim::AdamOptions(1e-2));
  torch::Tensor truth;
  const PointBatch batch = whole_scan(spec, two_bars(5), &truth);
  auto bce = [](const torch::Tensor& l, const torch::Tensor& t) { return torch::binary_cross_entropy_with_logits(l, t); };
  fit_one_batch(*net, optim, batch, truth, 3, bce);
  std::vector<torch::Tensor> out{net->forward(batch).detach().clone()};
  for (const auto& p : net->parameters()) out.push_back(p.detach().clone());
  return out;
}

/// An element-wise chain and a matrix product on activations of 48 MB, as a network's step makes
/// them: every intermediate is a fresh tensor.
double large_step() {
  torch::NoGradGuard no_grad;
  const torch::Tensor a = torch::full({3000, 4000}, 0.5f);
  const torch::Tensor b = (a * 2 + 1).relu().sqrt();
  const torch::Tensor c = b.mm(torch::full({4000, 64}, 0.25f));
  return (b.sum() + c.sum()).item<double>();
}

/// Minor page faults per call of large_step over `n` calls after one warm-up call.
double faults_per_step(int n) {
  large_step();
  const long before = minor_faults();
  for (int i = 0; i < n; ++i) large_step();
  return double(minor_faults() - before) / n;
}

}  // namespace

TEST(CpuAllocator, SizeClassesCoverTheRequestWithinAQuarter) {
  for (std::size_t n : {std::size_t(1), std::size_t(64), std::size_t(65), std::size_t(1000), std::size_t(4096),
                        std::size_t(16385), std::size_t(1) << 20, (std::size_t(1) << 20) + 1, std::size_t(335) << 20}) {
    const std::size_t c = cpu_cache_class(n);
    EXPECT_GE(c, n);
    EXPECT_EQ(c % 64, 0u) << n;
    EXPECT_LE(double(c), 1.25 * double(n) + 64) << n;
  }
  // Four classes per power of two: 2^20 ... 2^21 are 2^20, 1.25, 1.5, 1.75 MiB and 2 MiB.
  EXPECT_EQ(cpu_cache_class((std::size_t(1) << 20) + 1), std::size_t(5) << 18);
  EXPECT_EQ(cpu_cache_class((std::size_t(7) << 18) + 1), std::size_t(1) << 21);
}

TEST(CpuAllocator, TrainingIsBitIdenticalWithTheCache) {
  ASSERT_EQ(cpu_cache_stats().hits + cpu_cache_stats().misses, 0u) << "installed before the test";
  const std::vector<torch::Tensor> plain = short_training();
  ASSERT_TRUE(install_cpu_cache());
  const std::vector<torch::Tensor> cached = short_training();
  ASSERT_EQ(plain.size(), cached.size());
  for (std::size_t i = 0; i < plain.size(); ++i) EXPECT_TRUE(torch::equal(plain[i], cached[i])) << "tensor " << i;
  const CpuCacheStats s = cpu_cache_stats();
  EXPECT_GT(s.hits, s.misses) << "blocks are reused";
}

TEST(CpuAllocator, SteadyStepsTakeTenTimesFewerPageFaults) {
  const double before = faults_per_step(4);
  ASSERT_TRUE(install_cpu_cache());
  const double after = faults_per_step(4);
  // libtorch's own allocator maps every block above glibc's threshold afresh: ~12 000 4 KiB pages
  // of activations are faulted in per step.
  EXPECT_GT(before, 5000) << "the workload does not fault: the comparison says nothing";
  EXPECT_LT(after * 10, before) << before << " -> " << after << " faults per step";
}
