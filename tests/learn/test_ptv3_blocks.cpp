// PTv3 layers: pooling parents and inverse against a brute-force grouping of the voxels by their
// parent cell, pooled codes against a fresh serialization of the parents, pooled features against
// a per-cell max, unpooling's skip, the block's residual paths and DropPath, the stem.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "trussseg/learn/ptv3/blocks.hpp"

using namespace trussseg::learn::ptv3;

namespace {

/// Unique voxels of two scans in [0, 13)^3, in random row order.
torch::Tensor random_grid(unsigned seed, int per_scan = 150) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 12);
  std::set<std::array<int, 4>> seen;
  std::vector<std::int32_t> g;
  for (int b = 0; b < 2; ++b)
    while (int(seen.size()) < per_scan * (b + 1)) {
      const std::array<int, 4> c{b, u(rng), u(rng), u(rng)};
      if (seen.insert(c).second) g.insert(g.end(), c.begin(), c.end());
    }
  // Interleave the scans' rows so that rows are not grouped by batch.
  const std::int64_t n = std::int64_t(g.size() / 4);
  std::vector<std::int64_t> perm(static_cast<std::size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<std::int32_t> out;
  for (std::int64_t r : perm) out.insert(out.end(), g.begin() + 4 * r, g.begin() + 4 * r + 4);
  return torch::tensor(out, torch::kInt32).reshape({n, 4});
}

std::array<int, 4> parent_of(const torch::Tensor& grid, std::int64_t i) {
  const auto g = grid.accessor<std::int32_t, 2>();
  return {g[i][0], g[i][1] / 2, g[i][2] / 2, g[i][3] / 2};
}

}  // namespace

TEST(Ptv3Blocks, PoolingParentsAreTheParentCells) {
  const torch::Tensor grid = random_grid(1);
  const std::int64_t n = grid.size(0);
  torch::manual_seed(0);
  SerializedPoints p = serialize_points(grid, torch::randn({n, 8}), std::vector<SerialOrder>(kDefaultOrders.begin(), kDefaultOrders.end()));
  std::mt19937_64 rng(4);
  shuffle_orders(p, rng);
  const PoolingParents parents = pooling_parents(p);
  // Brute force: group rows by (batch, x / 2, y / 2, z / 2).
  std::map<std::array<int, 4>, std::vector<std::int64_t>> groups;
  for (std::int64_t i = 0; i < n; ++i) groups[parent_of(grid, i)].push_back(i);
  ASSERT_EQ(parents.head.numel(), std::int64_t(groups.size()));
  const auto cl = parents.cluster.accessor<std::int64_t, 1>();
  for (const auto& [cell, rows] : groups) {
    const std::int64_t c = cl[rows[0]];
    for (std::int64_t r : rows) EXPECT_EQ(cl[r], c);
    EXPECT_EQ(parents.head[c].item<std::int64_t>(), *std::min_element(rows.begin(), rows.end()));
  }
  // Parents are numbered along the first order.
  const torch::Tensor code0 = p.code[0];
  const auto code = code0.accessor<std::int64_t, 1>();
  for (std::int64_t i = 0; i < n; ++i)
    for (std::int64_t j = 0; j < n; j += 7)
      if (cl[i] != cl[j]) EXPECT_EQ(cl[i] < cl[j], code[i] < code[j]);
}

TEST(Ptv3Blocks, PoolingGivesTheParentsTheirOwnCodesAndTheMaxOfTheirChildren) {
  const torch::Tensor grid = random_grid(2);
  const std::int64_t n = grid.size(0);
  torch::manual_seed(1);
  const std::vector<SerialOrder> orders(kDefaultOrders.begin(), kDefaultOrders.end());
  const SerializedPoints p = serialize_points(grid, torch::randn({n, 5}), orders);
  Pooling pool(5, 6);
  pool->eval();  // fresh BatchNorm statistics: x / sqrt(1 + eps)
  torch::NoGradGuard g;
  const auto [q, cluster] = pool->forward(p);
  const std::int64_t m = q.grid.size(0);
  // Each parent's codes are its own serialization one level up.
  for (std::int64_t i = 0; i < m; ++i) {
    const auto c = q.grid[i];
    for (std::size_t k = 0; k < orders.size(); ++k)
      EXPECT_EQ(std::uint64_t(q.code[std::int64_t(k)][i].item<std::int64_t>()),
                serial_code(orders[k], c[0].item<int>(), std::uint32_t(c[1].item<int>()), std::uint32_t(c[2].item<int>()),
                            std::uint32_t(c[3].item<int>()), p.depth - 1));
  }
  for (std::size_t k = 0; k < orders.size(); ++k) {
    const torch::Tensor sorted = q.code[std::int64_t(k)].index_select(0, q.order[std::int64_t(k)]);
    EXPECT_TRUE((sorted.slice(0, 1) > sorted.slice(0, 0, m - 1)).all().item<bool>());
    EXPECT_TRUE(q.order[std::int64_t(k)].index_select(0, q.inverse[std::int64_t(k)]).equal(torch::arange(m)));
  }
  EXPECT_EQ(q.counts.size(), 2u);
  EXPECT_EQ(q.counts[0] + q.counts[1], m);
  // Features: GELU(BN(max of the children's projections)), per cell by brute force.
  const torch::Tensor proj = pool->proj->forward(p.feat);
  for (std::int64_t i = 0; i < m; ++i) {
    torch::Tensor mx = torch::full({6}, -1e30);
    const std::array<int, 4> cell{q.grid[i][0].item<int>(), q.grid[i][1].item<int>(), q.grid[i][2].item<int>(), q.grid[i][3].item<int>()};
    int children = 0;
    for (std::int64_t r = 0; r < n; ++r)
      if (parent_of(grid, r) == cell) {
        mx = torch::max(mx, proj[r]);
        ++children;
        EXPECT_EQ(cluster[r].item<std::int64_t>(), i);
      }
    ASSERT_GT(children, 0);
    const torch::Tensor want = torch::gelu(mx / std::sqrt(1 + 1e-3) * pool->norm->weight + pool->norm->bias);
    EXPECT_TRUE(torch::allclose(q.feat[i], want, 1e-5, 1e-5));
  }
}

TEST(Ptv3Blocks, UnpoolingAddsTheParentsProjectionToTheSkip) {
  const torch::Tensor grid = random_grid(3, 60);
  const std::int64_t n = grid.size(0);
  torch::manual_seed(2);
  const SerializedPoints p = serialize_points(grid, torch::randn({n, 4}), {SerialOrder::z});
  Pooling pool(4, 8);
  Unpooling unpool(8, 4, 3);
  pool->eval();
  unpool->eval();
  torch::NoGradGuard g;
  const auto [q, cluster] = pool->forward(p);
  const torch::Tensor out = unpool->forward(q.feat, p, cluster);
  const double s = 1 / std::sqrt(1 + 1e-3);
  for (std::int64_t r = 0; r < n; r += 5) {
    const torch::Tensor skip = torch::gelu(unpool->proj_skip->forward(p.feat[r]) * s);
    const torch::Tensor up = torch::gelu(unpool->proj->forward(q.feat[cluster[r].item<std::int64_t>()]) * s);
    EXPECT_TRUE(torch::allclose(out[r], skip + up, 1e-5, 1e-5));
  }
}

TEST(Ptv3Blocks, BlockKeepsShapeTrainsAndDropPathActsPerRowInTrainingOnly) {
  const torch::Tensor grid = random_grid(4, 80);
  const std::int64_t n = grid.size(0);
  torch::manual_seed(3);
  const std::vector<SerialOrder> orders(kDefaultOrders.begin(), kDefaultOrders.end());
  SerializedPoints p = serialize_points(grid, torch::randn({n, 16}).requires_grad_(true), orders);
  BlockOptions o(16, 2, 32);
  o.order_index = 5;  // wraps to order 1
  Block block(o);
  const torch::Tensor y = block->forward(p);
  ASSERT_EQ(y.sizes(), p.feat.sizes());
  y.pow(2).sum().backward();
  for (const auto& item : block->named_parameters()) {
    ASSERT_TRUE(item.value().grad().defined()) << item.key();
    EXPECT_GT(item.value().grad().abs().sum().item<double>(), 0) << item.key();
  }
  // DropPath: identity at inference; in training rows are kept whole or dropped whole.
  const torch::Tensor x = torch::ones({20000, 3});
  EXPECT_TRUE(drop_path(x, 0.3, false).equal(x));
  const torch::Tensor d = drop_path(x, 0.3, true);
  const torch::Tensor kept = d.select(1, 0) > 0;
  EXPECT_TRUE((d.select(1, 1) > 0).equal(kept));
  EXPECT_NEAR(kept.to(torch::kFloat64).mean().item<double>(), 0.7, 0.02);
  EXPECT_NEAR(d.mean().item<double>(), 1.0, 0.03);
}

TEST(Ptv3Blocks, EmbeddingSeesAFiveCubeNeighbourhood) {
  // Two voxels 2 cells apart (inside each other's 5^3 window) and one 11 cells further.
  const torch::Tensor grid = torch::tensor({0, 0, 0, 0, 0, 2, 0, 0, 0, 13, 0, 0}, torch::kInt32).reshape({3, 4});
  torch::manual_seed(4);
  SerializedPoints p = serialize_points(grid, torch::zeros({3, 2}), {SerialOrder::z});
  Embedding stem(2, 4);
  stem->eval();
  torch::NoGradGuard g;
  const torch::Tensor base = stem->forward(p);
  p.feat = torch::tensor({0.f, 0.f, 1.f, 1.f, 0.f, 0.f}).reshape({3, 2});
  const torch::Tensor moved = stem->forward(p);
  EXPECT_FALSE(torch::allclose(moved[0], base[0]));  // sees voxel 1
  EXPECT_TRUE(torch::allclose(moved[2], base[2]));   // too far
}
