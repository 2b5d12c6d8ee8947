// Data-parallel training (learn/distributed.hpp, learn/shard.hpp). The oracle of a group is one
// process: two ranks of batch 2 must reach the network one process of batch 4 reaches on the same
// scans (its scores, and its validation losses epoch by epoch), as PointNet with its per-scan normalization computes the same gradient either way (a
// BatchNorm over the batch would not: its statistics over 2 scans differ from those over 4).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "trussseg/io/pcd.hpp"
#include "trussseg/learn/features.hpp"
#include "trussseg/learn/model_dir.hpp"
#include "trussseg/learn/shard.hpp"

using namespace trussseg::learn;
namespace fs = std::filesystem;

TEST(Shard, RanksHoldEveryPositionOnce) {
  std::multiset<std::size_t> all;
  for (int r = 0; r < 3; ++r)
    for (std::size_t p : shard_positions(8, 3, r)) {
      EXPECT_EQ(int(p % 3), r);
      all.insert(p);
    }
  EXPECT_EQ(all, (std::multiset<std::size_t>{0, 1, 2, 3, 4, 5, 6, 7}));
}

// The draws of two ranks together are the draws of one process: each scan's samples (by its position
// in the whole list) with the same seeds, and the ranks take as many steps as each other.
TEST(Shard, TwoRanksDrawWhatOneProcessDraws) {
  const ShardPlan one{5, 1, 0, 2, 4};
  std::map<std::pair<std::size_t, std::uint64_t>, int> alone, group;
  for (const Draw& d : plan_epoch(one, 7, 3).draws) ++alone[{d.scan, d.seed}];
  std::size_t steps[2];
  for (int r = 0; r < 2; ++r) {
    const EpochDraws e = plan_epoch({5, 2, r, 2, 2}, 7, 3);
    steps[r] = e.steps;
    std::set<std::pair<std::size_t, std::uint64_t>> own;
    for (const Draw& d : e.draws) own.insert({d.scan * 2 + std::size_t(r), d.seed});
    for (const auto& k : own) ++group[k];  // a wrapped-around draw repeats one of the rank's own
  }
  EXPECT_EQ(alone, group);
  EXPECT_EQ(steps[0], steps[1]) << "rank 1 holds 2 scans, rank 0 3: it wraps around";
  EXPECT_EQ(steps[0], 3u);
  EXPECT_NE(plan_epoch(one, 7, 3).draws.front().seed, plan_epoch(one, 7, 4).draws.front().seed);
}

namespace {

const std::string kCli = std::string(TRUSSSEG_BINARY_DIR) + "/trussseg";

int run(const std::string& args) { return std::system(("timeout 120 " + kCli + " " + args + " >/dev/null 2>&1").c_str()); }

// The largest difference of the two models' scores over every point of the scans in `data`. Scores,
// not weights: the parameters the per-scan normalization cancels (a bias before a normalization;
// the global feature, one vector per scan added before head_first_sn) have a gradient of 0 in exact
// arithmetic and of rounding noise in float, which Adam scales to steps of +-lr. They differ
// between any two summation orders without changing any output; every other weight agrees to 1e-7.
double max_score_difference(const LoadedModel& a, const LoadedModel& b, const fs::path& data) {
  double worst = 0;
  for (const auto& f : fs::directory_iterator(data)) {
    if (f.path().extension() != ".pcd") continue;
    const ScanData scan = prepare_scan(trussseg::read_pcd(f.path()), a.normals, "label", f.path().filename().string());
    const auto sa = predict_scan(*a.net, a.spec, scan, a.points, torch::kCPU, 11);
    const auto sb = predict_scan(*b.net, b.spec, scan, b.points, torch::kCPU, 11);
    for (std::size_t i = 0; i < sa.size(); ++i)
      if (std::isfinite(sa[i])) worst = std::max(worst, std::abs(double(sa[i]) - double(sb[i])));
  }
  return worst;
}

// Column 3 (val_loss) of epochs.csv, epoch by epoch.
std::vector<double> val_losses(const fs::path& model) {
  std::ifstream in(model / "epochs.csv");
  std::string line;
  std::getline(in, line);  // header
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::size_t at = 0;
    for (int comma = 0; comma < 2; ++comma) at = line.find(',', at) + 1;
    out.push_back(std::stod(line.substr(at)));
  }
  return out;
}

}  // namespace

TEST(DistributedTraining, TwoRanksOfBatchTwoReachOneProcessOfBatchFour) {
  const fs::path dir = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_distributed";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "tiny.yaml") << "name: tiny\nchannels: 16\nvertical_fov_deg: 45\nhorizontal_steps: 64\n";
  const std::string d = dir.string();
  ASSERT_EQ(run("simulate --scene ortho-test --sensor " + d + "/tiny.yaml --seed 3 --count 5 -o " + d + "/data"), 0);
  // 4 training scans and a global batch of 4: every step holds the same four samples in both runs.
  const std::string train = "train --model pointnet --features V --block 0 --points 256 --epochs 4 --lr 1e-4 "
                            "--threads 1 --data " + d + "/data ";
  ASSERT_EQ(run(train + "--batch 4 -o " + d + "/one"), 0);
  ASSERT_EQ(run(train + "--batch 2 --nproc 2 -o " + d + "/two"), 0);
  ASSERT_EQ(run(train + "--batch 2 -o " + d + "/small-batch"), 0);
  const LoadedModel one = load_model_dir(dir / "one", torch::kCPU), two = load_model_dir(dir / "two", torch::kCPU),
                    small = load_model_dir(dir / "small-batch", torch::kCPU);
  // model.pt holds the best epoch's weights: the last one, after all 4 steps, in both runs.
  ASSERT_EQ(one.meta["training"]["best_epoch"], 4);
  ASSERT_EQ(two.meta["training"]["best_epoch"], 4);
  // Tolerance: the two ranks' gradients are summed in another order than one batch's (float
  // rounding, ~1e-7 relative), and 4 steps carry that into the scores (probabilities) far below 1e-5.
  const double tolerance = 1e-5;
  const fs::path data = dir / "data";
  const double group = max_score_difference(one, two, data), other = max_score_difference(one, small, data);
  std::printf("largest score difference: two ranks %.3g, batch 2 alone %.3g\n", group, other);
  EXPECT_LE(group, tolerance);
  // The comparison can fail: another batch size moves the scores far more than the tolerance.
  // The validation loss after each step (the ranks add their shares of it up).
  const auto loss_one = val_losses(dir / "one"), loss_two = val_losses(dir / "two");
  ASSERT_EQ(loss_one.size(), 4u);
  ASSERT_EQ(loss_two.size(), 4u);
  for (std::size_t e = 0; e < 4; ++e) EXPECT_NEAR(loss_one[e], loss_two[e], 1e-6 * loss_one[e]) << "epoch " << e + 1;
  EXPECT_GT(other, 30 * tolerance);
}
