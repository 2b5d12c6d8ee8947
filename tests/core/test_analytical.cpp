#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <map>
#include <string>

#include "test_analytical_scenes.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/seg/analytical.hpp"

using namespace trussseg;
namespace tt = trussseg::testing;

namespace {

tt::Scene bars_on_ground() {
  tt::Scene s;
  s.ground_z = -1.5f;
  s.max_range = 20.0f;
  for (auto [x, y] : {std::pair{3.0f, 0.0f}, {-2.5f, 2.0f}, {0.5f, -3.5f}, {-4.0f, -4.0f}, {6.0f, 3.0f}})
    s.bars.push_back(tt::vertical_bar(x, y));
  return s;
}

double iou(const std::vector<std::uint8_t>& pred, const std::vector<std::int8_t>& truth) {
  std::size_t tp = 0, fp = 0, fn = 0;
  for (std::size_t i = 0; i < pred.size(); ++i) {
    if (truth[i] < 0) continue;
    tp += pred[i] && truth[i] == 1;
    fp += pred[i] && truth[i] == 0;
    fn += !pred[i] && truth[i] == 1;
  }
  return tp + fp + fn ? double(tp) / double(tp + fp + fn) : 1.0;
}

}  // namespace

TEST(Analytical, CoarseSplitOfPlaneWithVerticalBars) {
  tt::Scan scan = tt::cast(bars_on_ground(), 512, 128, 45.0f, 0.005f);
  AnalyticalSegmenter seg(analytical_config_for_mode("wofine"));
  const float slab = seg.config().ransac.distance_threshold;  // the authors' 0.8 m
  AnalyticalResult r = seg.segment(scan.points, scan.width, scan.height);
  ASSERT_TRUE(r.plane_found);
  EXPECT_GT(r.plane.z(), 0.999f);
  EXPECT_NEAR(r.plane[3], 1.5f, 0.1f);  // consensus lets the slab drift up a little
  std::size_t checked = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (scan.truth[i] < 0) {
      EXPECT_EQ(r.pred[i], 0);
      continue;
    }
    const float h = scan.points[i].z() + 1.5f;
    if (scan.truth[i] == 0) {
      EXPECT_EQ(r.coarse_ground[i], 1) << i;  // the flat ground is entirely in the slab
    } else if (h > slab + 0.15f) {
      EXPECT_EQ(r.coarse_ground[i], 0) << i;  // bar points above the slab are coarse structure
      ++checked;
    } else if (h < slab - 0.15f) {
      EXPECT_EQ(r.coarse_ground[i], 1) << i;
    }
  }
  EXPECT_GT(checked, 1000u);
}

TEST(Analytical, FineStepRecoversBarStubsInsideTheSlab) {
  tt::Scan scan = tt::cast(bars_on_ground(), 512, 128, 45.0f, 0.005f);
  const auto wofine = AnalyticalSegmenter(analytical_config_for_mode("wofine")).segment(scan.points, scan.width, scan.height);
  const double base = iou(wofine.pred, scan.truth);
  for (const std::string mode : {"magnitude", "hybrid", "improved"}) {
    const auto r = AnalyticalSegmenter(analytical_config_for_mode(mode)).segment(scan.points, scan.width, scan.height);
    EXPECT_GT(iou(r.pred, scan.truth), base + 0.02) << mode;
    EXPECT_GT(iou(r.pred, scan.truth), 0.95) << mode;
  }
  // The paper's weak variants fail here for known reasons: far ground rings give line-like
  // neighbourhoods, hence elongated regions that pass the ratio test; without the coarse step a
  // whole 5.5 m bar is one region, longer than the 2 m magnitude limit. (wocoarse_ratio, with the
  // authors' 0.075 ratio limit, keeps most bar faces of this clean scene.)
  for (const std::string mode : {"ratio", "wocoarse_magnitude", "wocoarse_hybrid"}) {
    const auto r = AnalyticalSegmenter(analytical_config_for_mode(mode)).segment(scan.points, scan.width, scan.height);
    EXPECT_LT(iou(r.pred, scan.truth), base) << mode;
  }
}

TEST(Analytical, ImprovedModeRejectsATreeThePaperKeeps) {
  // A "tree": a 0.2 m square trunk (its faces look like bar faces) under a smooth 2 m canopy.
  tt::Scene s = bars_on_ground();
  const Eigen::Vector2f tree(-6.0f, -1.0f);
  s.bars.clear();
  s.bars.push_back(tt::vertical_bar(3, 0));
  tt::Scene with_tree = s;
  with_tree.spheres.push_back({Eigen::Vector3f(tree.x(), tree.y(), 3.5f), 2.0f});
  tt::Box trunk = tt::vertical_bar(tree.x(), tree.y(), 0.2f, -1.5f, 2.0f);
  // The trunk is background: cast it as a labelled bar, then relabel its hits.
  with_tree.bars.push_back(trunk);
  tt::Scan scan = tt::cast(with_tree, 512, 128, 45.0f, 0.005f);
  std::size_t tree_points = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (scan.truth[i] < 0) continue;
    const Eigen::Vector3f& p = scan.points[i];
    if ((p.head<2>() - tree).norm() < 2.5f && p.z() > -1.4f) scan.truth[i] = 0, ++tree_points;
  }
  ASSERT_GT(tree_points, 500u);
  auto tree_fp = [&](const AnalyticalResult& r) {
    std::size_t fp = 0;
    for (std::size_t i = 0; i < scan.points.size(); ++i)
      if (scan.truth[i] >= 0 && (scan.points[i].head<2>() - tree).norm() < 2.5f && r.pred[i]) ++fp;
    return double(fp) / double(tree_points);
  };
  const auto paper = AnalyticalSegmenter(analytical_config_for_mode("hybrid")).segment(scan.points, scan.width, scan.height);
  const auto improved = AnalyticalSegmenter(analytical_config_for_mode("improved")).segment(scan.points, scan.width, scan.height);
  EXPECT_GT(tree_fp(paper), 0.5);
  EXPECT_LT(tree_fp(improved), 0.05);
  EXPECT_GT(iou(improved.pred, scan.truth), 0.9);
}

TEST(Analytical, CoplanarLatticeFaceIsNotTakenForASupportSurface) {
  // A lattice wall at x = 3: vertical and horizontal bars whose sensor-facing faces are coplanar,
  // so region growing joins them at the nodes into one broad, sparse planar region.
  tt::Scene s;
  s.max_range = 20.0f;
  for (float y = -4; y <= 4; y += 2) s.bars.push_back(tt::Box{{3.0f, y - 0.075f, -1.5f}, {3.15f, y + 0.075f, 4.5f}});
  for (float z = -0.5f; z <= 4.5f; z += 2) s.bars.push_back(tt::Box{{3.0f, -4.075f, z - 0.075f}, {3.15f, 4.075f, z + 0.075f}});
  tt::Scan scan = tt::cast(s, 512, 128, 45.0f, 0.005f);
  AnalyticalConfig with = analytical_config_for_mode("improved"), without = with;
  without.support_min_fill = 0;
  const auto a = AnalyticalSegmenter(with).segment(scan.points, scan.width, scan.height);
  const auto b = AnalyticalSegmenter(without).segment(scan.points, scan.width, scan.height);
  EXPECT_GT(iou(a.pred, scan.truth), 0.9);
  EXPECT_LT(iou(b.pred, scan.truth), iou(a.pred, scan.truth) - 0.1);
}

TEST(Analytical, OrganizedAndTreePathsAgree) {
  tt::Scene s = bars_on_ground();
  s.spheres.push_back({Eigen::Vector3f(-5, 3, 0), 1.2f});
  tt::Scan scan = tt::cast(s, 512, 128, 45.0f, 0.008f, 7);
  std::map<std::string, std::array<double, 2>> score;  // IoU against the cast's truth: organized, tree
  for (const auto& mode : analytical_mode_names()) {
    AnalyticalSegmenter seg(analytical_config_for_mode(mode));
    const auto a = seg.segment(scan.points, scan.width, scan.height);
    const auto b = seg.segment(scan.points);
    score[mode] = {iou(a.pred, scan.truth), iou(b.pred, scan.truth)};
    // The ratio variants accept ground-ring fragments whose exact shape depends on the
    // neighbourhoods: they are judged against the truth below, not point by point.
    if (mode == "ratio" || mode == "wocoarse_ratio") continue;
    // The window kNN differs from the exact kNN only at silhouettes and far, sparse points. The
    // paper modes take 30-point normals (the authors' settings), which a 7 x 7 window holds less
    // often at range (docs/results/peer-rs-seg.md): both paths score within 2 points of IoU with the coarse
    // step and within 5 without it.
    const bool no_coarse = mode.rfind("wocoarse_", 0) == 0;
    EXPECT_NEAR(score[mode][0], score[mode][1], no_coarse ? 0.05 : 0.02) << mode;
    std::size_t agree = 0, valid = 0;
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      if (scan.truth[i] < 0) continue;
      ++valid;
      agree += a.pred[i] == b.pred[i];
    }
    // The variants without the coarse step grow regions over the whole scan from 30-point normals
    // (the authors' settings), which a 7 x 7 window holds less often at range: 97 % there.
    EXPECT_GE(double(agree) / double(valid), no_coarse ? 0.97 : 0.99) << mode;
  }
  // The ratio variants, each path against the truth. On the range image the far ground rings
  // give line-like windows whose regions pass the ratio test (FineStepRecoversBarStubsInsideTheSlab):
  // ratio falls far below the coarse step alone. (wocoarse_ratio, with the authors' own settings
  // for it, 10 neighbours and ratio 0.075, no longer does.) The exact kNN of the k-d tree reaches
  // across rings, so there the ratio test keeps at least the coarse step's IoU.
  EXPECT_LT(score["ratio"][0], score["wofine"][0] - 0.1);
  EXPECT_GE(score["ratio"][1], score["wofine"][1]);
}

TEST(Analytical, RowStepSegmentsEveryNthRowAndGivesTheRestANeighboursDecision) {
  tt::Scene s = bars_on_ground();
  s.spheres.push_back({Eigen::Vector3f(-5, 3, 0), 1.2f});
  const tt::Scan scan = tt::cast(s, 512, 128, 45.0f, 0.008f, 3);
  AnalyticalConfig every = analytical_config_for_mode("improved");
  every.row_step = 1;
  // The range smoothing of the normals reads the full image (the odd rows too, as the mixed-pixel
  // filter does), so only without it are the even rows the segmentation of the even-row image.
  every.range_smoothing.window = 0;
  AnalyticalConfig second = every;
  second.row_step = 2;
  const auto r = AnalyticalSegmenter(second).segment(scan.points, scan.width, scan.height);
  // The even rows are exactly the segmentation of the image made of the even rows.
  const std::size_t w = std::size_t(scan.width);
  std::vector<Eigen::Vector3f> even;
  for (int row = 0; row < scan.height; row += 2)
    even.insert(even.end(), scan.points.begin() + std::ptrdiff_t(row * w), scan.points.begin() + std::ptrdiff_t((row + 1) * w));
  const auto e = AnalyticalSegmenter(every).segment(even, scan.width, scan.height / 2);
  std::size_t odd_checked = 0, odd_alone = 0;
  for (int row = 0; row < scan.height; ++row)
    for (std::size_t col = 0; col < w; ++col) {
      const std::size_t i = std::size_t(row) * w + col;
      if (!scan.points[i].allFinite()) {
        EXPECT_EQ(r.pred[i], 0);
        continue;
      }
      if (row % 2 == 0) {
        ASSERT_EQ(r.pred[i], e.pred[std::size_t(row / 2) * w + col]) << row << ' ' << col;
        continue;
      }
      // An odd row's decision is that of its nearest even-row pixel (rows above and below, this
      // column and the two beside it) within normals_max_distance, or the coarse one if none is.
      float best = second.normals.max_distance * second.normals.max_distance;
      int want = -1;
      for (int er : {row - 1, row + 1}) {
        if (er >= scan.height) continue;
        for (int dc : {0, -1, 1}) {
          const std::size_t cc = std::size_t((std::ptrdiff_t(col) + std::ptrdiff_t(w) + dc) % std::ptrdiff_t(w));
          const std::size_t j = std::size_t(er) * w + cc;
          const float d2 = (scan.points[j] - scan.points[i]).squaredNorm();
          if (d2 <= best && (want < 0 || d2 < best)) best = d2, want = e.pred[std::size_t(er / 2) * w + cc];
        }
      }
      EXPECT_EQ(int(r.pred[i]), want >= 0 ? want : int(!r.coarse_ground[i])) << row << ' ' << col;
      ++odd_checked;
      odd_alone += want < 0;
    }
  EXPECT_GT(odd_checked, 10000u);
  EXPECT_GT(odd_alone, 0u) << "far ground has no segmented pixel near enough";
  EXPECT_GT(iou(r.pred, scan.truth), 0.9);
  // Unorganized input has no rows: row_step changes nothing there.
  EXPECT_EQ(AnalyticalSegmenter(second).segment(scan.points).pred, AnalyticalSegmenter(every).segment(scan.points).pred);
}

// Clouds too small or too degenerate for any stage: the outcome follows from the rules alone.
// No region: every cloud has fewer distinct points than any preset's smallest region
// (rg_min_cluster_size 6 or 10), and identical points have no normal. No support plane from
// fewer than three voxels; the three-point cloud spans three voxels of one horizontal plane, which
// is then its support plane (the points are ground). With no region and no plane, the coarse step
// calls every point structure (not in a slab), the fine step changes nothing, and the density
// filter keeps a point only with enough other structure points within its radius.
TEST(Analytical, EveryModeGivesTheRulesOutcomeOnDegenerateClouds) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  struct Case {
    std::vector<Eigen::Vector3f> cloud;
    bool plane;  // a support plane exists (z = 3.02)
  };
  const std::vector<Case> cases = {
      {{}, false},
      {{{1, 2, 3}}, false},
      {{{1, 2, 3}, {1, 2, 3.1f}}, false},
      {{{0.02f, 0.02f, 3.02f}, {0.02f, 0.62f, 3.02f}, {0.62f, 0.02f, 3.02f}}, true},
      {std::vector<Eigen::Vector3f>(64, Eigen::Vector3f(nan, nan, nan)), false},
      {std::vector<Eigen::Vector3f>(64, Eigen::Vector3f(1, 1, 1)), false},
  };
  for (const auto& mode : analytical_mode_names()) {
    const AnalyticalConfig c = analytical_config_for_mode(mode);
    AnalyticalSegmenter seg(c);
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const auto& cloud = cases[k].cloud;
      // The rules' outcome, point by point.
      std::vector<std::uint8_t> want(cloud.size(), 0);
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (!cloud[i].allFinite() || !c.coarse || cases[k].plane) continue;  // background, ground
        int others = 0;
        for (std::size_t j = 0; j < cloud.size(); ++j)
          others += j != i && cloud[j].allFinite() && (cloud[j] - cloud[i]).norm() <= c.density_filter.radius;
        want[i] = !c.density || others >= c.density_filter.min_neighbours;
      }
      for (int layout = 0; layout < 2; ++layout) {
        const std::uint32_t w = layout && cloud.size() == 64 ? 8 : 0, h = w ? 8 : 0;
        AnalyticalResult r;
        ASSERT_NO_THROW(r = seg.segment(cloud, w, h)) << mode << " case " << k;
        EXPECT_EQ(r.pred, want) << mode << " case " << k << " layout " << layout;
        ASSERT_EQ(r.coarse_ground.size(), cloud.size());
        EXPECT_TRUE(r.clusters.empty()) << mode << " case " << k;
        EXPECT_EQ(r.region, std::vector<std::int32_t>(cloud.size(), -1)) << mode << " case " << k;
        EXPECT_EQ(r.plane_found, c.coarse && cases[k].plane) << mode << " case " << k;
        if (r.plane_found) {
          EXPECT_NEAR(std::abs(r.plane.z()), 1.0f, 1e-5f) << mode;
          EXPECT_NEAR(std::abs(r.plane[3]), 3.02f, 1e-4f) << mode;
        }
        for (std::size_t i = 0; i < cloud.size(); ++i)
          EXPECT_EQ(r.coarse_ground[i], r.plane_found && cloud[i].allFinite()) << mode << " case " << k;
      }
    }
  }
}

// Width and height take PointCloud's uint32: a layout that does not describe the points (here
// one wider than an int) is unorganized, not a negative width.
TEST(Analytical, LayoutsThatDoNotMatchThePointsAreUnorganized) {
  tt::Scan scan = tt::cast(bars_on_ground(), 64, 16, 45.0f, 0.005f);
  AnalyticalSegmenter seg(analytical_config_for_mode("hybrid"));
  const auto unorganized = seg.segment(scan.points);
  EXPECT_EQ(seg.segment(scan.points, 4294967295u, 2).pred, unorganized.pred);
  EXPECT_EQ(seg.segment(scan.points, std::uint32_t(scan.points.size()), 1).pred, unorganized.pred);
  EXPECT_EQ(seg.segment(scan.points, 0, std::uint32_t(scan.points.size())).pred, unorganized.pred);
}

TEST(Analytical, InvalidConfigThrows) {
  AnalyticalConfig c;
  c.density_filter.radius = -1;
  EXPECT_THROW(AnalyticalSegmenter{c}, InputError);
  c = {};
  c.mode = AnalyticalMode(200);  // a value outside the enumerators (only by a cast)
  EXPECT_THROW(AnalyticalSegmenter{c}, InputError);
  c = {};
  c.cluster_check.check = ClusterCheck(7);
  EXPECT_THROW(AnalyticalSegmenter{c}, InputError);
}

TEST(Analytical, RangeSmoothedNormalsKeepNoisyCloseBarFacesInRegions) {
  // Bars 2-3.6 m from the sensor with the realistic sensor's 1.5 cm of range noise
  // (docs/results/sensor.md): at that range a bar face's 8-point neighbourhood spans a few centimetres,
  // so its normals scatter beyond the region-growing angle and a third of the bar points join no
  // bar-face region. Smoothed ranges for the normals put clearly more of them into bar-face
  // regions (about 66 -> 75 % here), and the decisions do not get worse.
  tt::Scene scene;
  scene.ground_z = -1.5f;
  scene.max_range = 20.0f;
  for (auto [x, y] : {std::pair{2.0f, 0.0f}, {-1.5f, 1.5f}, {0.5f, -2.5f}, {-2.5f, -2.0f}, {3.0f, 2.0f}})
    scene.bars.push_back(tt::vertical_bar(x, y));
  AnalyticalConfig on = analytical_config_for_mode("improved");
  ASSERT_GT(on.range_smoothing.window, 0);
  AnalyticalConfig off = on;
  off.range_smoothing.window = 0;
  for (unsigned seed : {5u, 6u, 7u}) {
    const tt::Scan scan = tt::cast(scene, 512, 128, 45.0f, 0.015f, seed);
    auto in_bar_faces = [&](const AnalyticalResult& r) {
      std::size_t n = 0;
      for (std::size_t i = 0; i < scan.points.size(); ++i)
        n += scan.truth[i] == 1 && r.region[i] >= 0 && r.clusters[std::size_t(r.region[i])].accepted;
      return double(n);
    };
    double bar_points = 0;
    for (auto t : scan.truth) bar_points += t == 1;
    ASSERT_GT(bar_points, 3000);
    const AnalyticalResult a = AnalyticalSegmenter(off).segment(scan.points, scan.width, scan.height);
    const AnalyticalResult b = AnalyticalSegmenter(on).segment(scan.points, scan.width, scan.height);
    SCOPED_TRACE(seed);
    EXPECT_GT(in_bar_faces(b), in_bar_faces(a) + 0.05 * bar_points);
    EXPECT_GE(iou(b.pred, scan.truth), iou(a.pred, scan.truth) - 1e-3);
    EXPECT_GT(iou(b.pred, scan.truth), 0.99);
  }
}
