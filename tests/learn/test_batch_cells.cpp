// learn/batch_cells: the cells of a batch of scans against a brute-force grouping of the points
// by (scan, floor(p / cell)), both origins, the mean features, the query lookup and the refusals.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/batch_cells.hpp"

using namespace trussseg;
using namespace trussseg::learn;

namespace {

using Key = std::array<int, 4>;  // scan, x, y, z

/// Two scans of points scattered around different places (negative coordinates among them), with
/// duplicates, so that cells hold one to many points; 3 features per point.
PointBatch two_scans(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.7f, 0.9f), f(-1.f, 1.f);
  std::vector<float> coord, feat;
  std::vector<std::int64_t> offset;
  const float centre[2][3] = {{-3.1f, 0.4f, -1.f}, {12.f, -7.3f, 2.2f}};
  for (int b = 0; b < 2; ++b) {
    for (int i = 0; i < 150 + 40 * b; ++i) {
      for (int k = 0; k < 3; ++k) coord.push_back(centre[b][k] + u(rng));
      if (i % 10 == 9)  // a copy of the previous point
        for (int k = 0; k < 3; ++k) coord[coord.size() - 3 + std::size_t(k)] = coord[coord.size() - 6 + std::size_t(k)];
      for (int k = 0; k < 3; ++k) feat.push_back(f(rng));
    }
    offset.push_back(std::int64_t(coord.size() / 3));
  }
  PointBatch p;
  p.coord = torch::from_blob(coord.data(), {std::int64_t(coord.size() / 3), 3}, torch::kFloat32).clone();
  p.feat = torch::from_blob(feat.data(), {std::int64_t(feat.size() / 3), 3}, torch::kFloat32).clone();
  p.offset = offset;
  return p;
}

/// Brute force: the (scan, cell) of every point, in double precision floor division; the scan's
/// smallest cell per axis for scan_minimum.
std::vector<Key> keys_of(const PointBatch& p, float cell, CellOrigin origin) {
  std::vector<Key> keys;
  const auto c = p.coord.accessor<float, 2>();
  std::int64_t first = 0;
  for (std::size_t b = 0; b < p.offset.size(); ++b) {
    std::array<int, 3> lo{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), std::numeric_limits<int>::max()};
    const std::size_t from = keys.size();
    for (std::int64_t i = first; i < p.offset[b]; ++i) {
      Key k{int(b), 0, 0, 0};
      for (int a = 0; a < 3; ++a) {
        k[std::size_t(a + 1)] = int(std::floor(double(c[i][a]) / double(cell)));
        lo[std::size_t(a)] = std::min(lo[std::size_t(a)], k[std::size_t(a + 1)]);
      }
      keys.push_back(k);
    }
    if (origin == CellOrigin::scan_minimum)
      for (std::size_t i = from; i < keys.size(); ++i)
        for (int a = 0; a < 3; ++a) keys[i][std::size_t(a + 1)] -= lo[std::size_t(a)];
    first = p.offset[b];
  }
  return keys;
}

CellOptions options(CellOrigin origin) {
  CellOptions o;
  o.cell = 0.25f;
  o.origin = origin;
  o.model = "net";
  o.unit = "cells";
  return o;
}

/// The InputError message `f` throws ("" for none).
std::string error_of(const std::function<void()>& f) {
  try { f(); } catch (const InputError& e) { return e.what(); }
  return "";
}

}  // namespace

TEST(BatchCells, CellsAndMeanFeaturesAreThoseOfABruteForceGrouping) {
  const PointBatch p = two_scans(1);
  for (const CellOrigin origin : {CellOrigin::absolute, CellOrigin::scan_minimum}) {
    const BatchCells cells = batch_cells(p, options(origin));
    const std::vector<Key> keys = keys_of(p, 0.25f, origin);
    // Cells in the order of their first point, each point in the cell of its key.
    std::map<Key, std::int64_t> row_of;
    std::vector<Key> order;
    for (const Key& k : keys)
      if (row_of.try_emplace(k, std::int64_t(order.size())).second) order.push_back(k);
    ASSERT_EQ(cells.size(), std::int64_t(order.size()));
    ASSERT_EQ(cells.grid.sizes(), (std::vector<std::int64_t>{cells.size(), 4}));
    const auto g = cells.grid.accessor<std::int32_t, 2>();
    for (std::int64_t r = 0; r < cells.size(); ++r)
      for (int a = 0; a < 4; ++a) EXPECT_EQ(g[r][a], order[std::size_t(r)][std::size_t(a)]) << r;
    const auto idx = cells.index.accessor<std::int64_t, 1>();
    ASSERT_EQ(cells.index.size(0), std::int64_t(keys.size()));
    for (std::size_t i = 0; i < keys.size(); ++i) EXPECT_EQ(idx[std::int64_t(i)], row_of.at(keys[i])) << i;
    // Mean features, summed here in double.
    std::vector<std::array<double, 4>> sum(order.size(), {0, 0, 0, 0});
    const auto f = p.feat.accessor<float, 2>();
    for (std::size_t i = 0; i < keys.size(); ++i) {
      auto& s = sum[std::size_t(row_of.at(keys[i]))];
      for (int k = 0; k < 3; ++k) s[std::size_t(k)] += f[std::int64_t(i)][k];
      s[3] += 1;
    }
    const auto m = cells.feat.accessor<float, 2>();
    bool several = false;
    for (std::size_t r = 0; r < order.size(); ++r) {
      several |= sum[r][3] > 1;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(m[std::int64_t(r)][k], sum[r][std::size_t(k)] / sum[r][3], 1e-6);
    }
    EXPECT_TRUE(several) << "some cells hold several points";
    if (origin == CellOrigin::scan_minimum) {
      EXPECT_EQ(cells.grid.slice(1, 1).min().item<int>(), 0);
    } else {
      EXPECT_LT(cells.grid.slice(1, 1).min().item<int>(), 0) << "negative cells stay negative";
    }
  }
}

TEST(BatchCells, PointsScoreAsTheirCellAndQueriesOutsideEveryCellScoreZero) {
  PointBatch p = two_scans(2);
  for (const CellOrigin origin : {CellOrigin::absolute, CellOrigin::scan_minimum}) {
    const CellOptions o = options(origin);
    PointBatch q = p;
    const BatchCells cells = batch_cells(q, o);
    const torch::Tensor score = torch::arange(cells.size(), torch::kFloat32) + 1;  // row r scores r + 1
    const torch::Tensor own = point_scores(cells, q, score, o);
    EXPECT_TRUE(torch::equal(own, cells.index.to(torch::kFloat32) + 1));
    // Queries: every encoder point of each scan, then one far from it; scan 0's points asked of
    // scan 1 fall in no cell of scan 1 (the scans are 15 m apart).
    const torch::Tensor s0 = p.coord.slice(0, 0, p.offset[0]), s1 = p.coord.slice(0, p.offset[0], p.offset[1]);
    const torch::Tensor far = torch::tensor({{100.f, 100.f, 100.f}});
    q.query_coord = torch::cat({s0, far, s0, s1, far});
    q.query_feat = torch::zeros({q.query_coord.size(0), 3});
    const std::int64_t n0 = s0.size(0), n1 = s1.size(0);
    q.query_offset = {n0 + 1, n0 + 1 + n0 + n1 + 1};
    const torch::Tensor got = point_scores(cells, q, score, o);
    ASSERT_EQ(got.size(0), q.query_coord.size(0));
    const torch::Tensor want0 = cells.index.slice(0, 0, n0).to(torch::kFloat32) + 1;
    const torch::Tensor want1 = cells.index.slice(0, n0, n0 + n1).to(torch::kFloat32) + 1;
    EXPECT_TRUE(torch::equal(got.slice(0, 0, n0), want0));
    EXPECT_EQ(got[n0].item<float>(), 0.f);
    EXPECT_EQ(got.slice(0, n0 + 1, n0 + 1 + n0).abs().sum().item<float>(), 0.f) << "scan 0's points in scan 1";
    EXPECT_TRUE(torch::equal(got.slice(0, n0 + 1 + n0, n0 + 1 + n0 + n1), want1));
    EXPECT_EQ(got[-1].item<float>(), 0.f);
  }
}

TEST(BatchCells, RefusesNonFiniteAndFarPointsNamingTheModel) {
  PointBatch p = two_scans(3);
  // A NaN fails the extent test already (the largest |coordinate| is NaN), with the same message.
  p.coord[5][1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(error_of([&] { batch_cells(p, options(CellOrigin::absolute)); }), "net: a point lies more than 32767 cells from the origin");
  // 32767 cells of 0.25 m reach 8191.75 m; shifted coordinates only half as far.
  p = two_scans(3);
  p.coord[7][2] = 5000.f;
  EXPECT_NO_THROW(batch_cells(p, options(CellOrigin::absolute)));
  EXPECT_EQ(error_of([&] { batch_cells(p, options(CellOrigin::scan_minimum)); }),
            "net: a point lies more than 16383 cells from the origin");
  p.coord[7][2] = -9000.f;
  CellOptions voxels = options(CellOrigin::absolute);
  voxels.unit = "voxels";
  EXPECT_EQ(error_of([&] { batch_cells(p, voxels); }), "net: a point lies more than 32767 voxels from the origin");
}
