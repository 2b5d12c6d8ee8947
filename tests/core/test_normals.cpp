#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "test_analytical_scenes.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/seg/normals.hpp"

using namespace trussseg;
namespace tt = trussseg::testing;

namespace {

// Fraction of valid points whose normal is within `deg` of the analytic normal (sign included).
double fraction_within(const Normals& n, const tt::Scan& scan, float deg, std::span<const std::uint8_t> only = {}) {
  std::size_t ok = 0, total = 0;
  const float cos_tol = std::cos(deg * 3.14159265f / 180);
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (scan.truth[i] < 0 || (!only.empty() && !only[i])) continue;
    ++total;
    if (n.normal[i].allFinite() && n.normal[i].dot(scan.normal[i]) > cos_tol) ++ok;
  }
  return total ? double(ok) / double(total) : 0.0;
}

/// Two bars and a sphere on the ground, 512 x 128 rays, 5 mm range noise.
tt::Scan noisy_scan() {
  tt::Scene scene;
  scene.bars.push_back(tt::vertical_bar(3, 0));
  scene.bars.push_back(tt::vertical_bar(-2, 2.5f));
  scene.spheres.push_back({Eigen::Vector3f(-4, -3, 0), 1.5f});
  scene.max_range = 20.0f;
  return tt::cast(scene, 512, 128, 45.0f, 0.005f);
}

}  // namespace

TEST(Normals, PlaneUnorganizedMatchesAnalyticNormalAndZeroCurvature) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-2, 2);
  const Eigen::Vector3f n = Eigen::Vector3f(0.3f, -0.2f, 1.0f).normalized();
  const Eigen::Vector3f e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  const Eigen::Vector3f centre(1, 2, -3);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 2000; ++i) pts.push_back(centre + u(rng) * e1 + u(rng) * e2);
  Normals out = estimate_normals(pts);
  ASSERT_EQ(out.normal.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ASSERT_TRUE(out.normal[i].allFinite());
    EXPECT_NEAR(std::abs(out.normal[i].dot(n)), 1.0f, 1e-4f);
    EXPECT_NEAR(out.curvature[i], 0.0f, 1e-5f);
    // Oriented towards the viewpoint (origin).
    EXPECT_GT(out.normal[i].dot(-pts[i]), 0.0f);
  }
}

TEST(Normals, SphereNormalsAreRadialAndCurvatureMatchesTheory) {
  // Points on a sphere seen from its centre: every normal must point inwards along the radius.
  std::mt19937 rng(5);
  std::normal_distribution<float> g;
  const float radius = 2.0f;
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 20000; ++i) pts.push_back(Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized() * radius);
  NormalsConfig cfg;
  cfg.k = 20;
  Normals out = estimate_normals(pts, cfg);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ASSERT_TRUE(out.normal[i].allFinite());
    EXPECT_GT(out.normal[i].dot(-pts[i].normalized()), std::cos(3.0f * 3.14159265f / 180)) << i;
    EXPECT_LT(out.curvature[i], 0.01f);  // tiny patches of a 2 m sphere are nearly flat
    EXPECT_GE(out.curvature[i], 0.0f);
  }
}

TEST(Normals, OrganizedScanOfGroundAndSphereMatchesAnalyticNormals) {
  tt::Scene scene;
  scene.spheres.push_back({Eigen::Vector3f(4, 1, 0), 1.0f});
  scene.max_range = 25.0f;
  tt::Scan scan = tt::cast(scene, 512, 64, 40.0f);
  Normals organized = estimate_normals(scan.points, NormalsConfig{}, scan.width, scan.height);
  Normals tree = estimate_normals(scan.points, NormalsConfig{});
  // Edges of the sphere's silhouette and its tangent ring with the ground mix surfaces, so not 100 %.
  EXPECT_GT(fraction_within(organized, scan, 5.0f), 0.97);
  EXPECT_GT(fraction_within(tree, scan, 5.0f), 0.97);
  // NaN (no return) pixels get NaN normals.
  for (std::size_t i = 0; i < scan.points.size(); ++i)
    if (scan.truth[i] < 0) {
      EXPECT_FALSE(organized.normal[i].allFinite());
      EXPECT_TRUE(std::isnan(organized.curvature[i]));
    }
}

TEST(Normals, OrganizedAndTreePathsAgreeOnNoisyScan) {
  const tt::Scan scan = noisy_scan();
  Normals a = estimate_normals(scan.points, NormalsConfig{}, scan.width, scan.height);
  Normals b = estimate_normals(scan.points, NormalsConfig{});
  std::size_t agree = 0, valid = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (scan.truth[i] < 0) continue;
    ++valid;
    if (a.normal[i].allFinite() && b.normal[i].allFinite() && std::abs(a.normal[i].dot(b.normal[i])) > 0.97f) ++agree;
  }
  EXPECT_GT(double(agree) / double(valid), 0.95);
}

TEST(Normals, MaskRestrictsEstimationAndNeighbours) {
  tt::Scene scene;
  scene.bars.push_back(tt::vertical_bar(2, 0, 0.3f));
  scene.max_range = 15.0f;
  tt::Scan scan = tt::cast(scene, 512, 64, 40.0f);
  std::vector<std::uint8_t> ground(scan.points.size());
  for (std::size_t i = 0; i < ground.size(); ++i) ground[i] = scan.truth[i] == 0;
  for (bool organized : {true, false}) {
    Normals n = organized ? estimate_normals(scan.points, ground, NormalsConfig{}, scan.width, scan.height)
                          : estimate_normals(scan.points, ground, NormalsConfig{}, 0, 0);
    for (std::size_t i = 0; i < ground.size(); ++i) {
      if (ground[i]) {
        // Bar points are excluded from the neighbourhoods, so ground next to the bar stays flat.
        ASSERT_TRUE(n.normal[i].allFinite()) << i;
        EXPECT_GT(n.normal[i].z(), 0.999f) << i;
      } else {
        EXPECT_FALSE(n.normal[i].allFinite());
      }
    }
  }
}

TEST(Normals, DegenerateInputsGiveNaNWithoutCrashing) {
  std::vector<Eigen::Vector3f> none;
  EXPECT_TRUE(estimate_normals(none).normal.empty());
  std::vector<Eigen::Vector3f> two{{0, 0, 1}, {0, 1, 1}};
  Normals n2 = estimate_normals(two);
  EXPECT_FALSE(n2.normal[0].allFinite());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> all_nan(64, Eigen::Vector3f(nan, nan, nan));
  Normals n3 = estimate_normals(all_nan, NormalsConfig{}, 8, 8);
  for (auto& v : n3.normal) EXPECT_FALSE(v.allFinite());
  Normals n4 = estimate_normals(all_nan);
  for (auto& v : n4.normal) EXPECT_FALSE(v.allFinite());
  std::vector<Eigen::Vector3f> same(20, Eigen::Vector3f(1, 1, 1));
  Normals n5 = estimate_normals(same);
  for (auto& v : n5.normal) EXPECT_FALSE(v.allFinite());
}

TEST(Normals, BadConfigThrowsInputError) {
  std::vector<Eigen::Vector3f> pts(10, Eigen::Vector3f(1, 2, 3));
  NormalsConfig bad;
  bad.k = 0;
  EXPECT_THROW(estimate_normals(pts, bad), InputError);
  bad = {};
  bad.max_distance = -1;
  EXPECT_THROW(estimate_normals(pts, bad, 5, 2), InputError);
  std::vector<std::uint8_t> wrong_mask(3, 1);
  EXPECT_THROW(estimate_normals(pts, wrong_mask, NormalsConfig{}, 0, 0), InputError);
}

// The block (SIMD) solver inside normals_from_neighbourhoods against an independent per-point
// reference on the same lists: the covariance in double and Eigen's iterative solver. Covers full
// and partial blocks, points without neighbours between members, and the spread and axis outputs.
TEST(Normals, BlockSolverMatchesPerPointDoublePrecisionReference) {
  const tt::Scan scan = noisy_scan();
  const NeighbourLists lists = normal_neighbourhoods(scan.points, {}, NormalsConfig{}, scan.width, scan.height);
  std::vector<float> spread;
  std::vector<Eigen::Vector3f> axis;
  const Normals got = normals_from_neighbourhoods(scan.points, lists, Eigen::Vector3f::Zero(), &spread, &axis);
  std::size_t compared = 0, normal_off = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const auto nb = lists.of(i);
    if (nb.size() < 3) {
      EXPECT_FALSE(got.normal[i].allFinite()) << i;
      continue;
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::int32_t j : nb) mean += scan.points[std::size_t(j)].cast<double>();
    mean /= double(nb.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::int32_t j : nb) {
      const Eigen::Vector3d d = scan.points[std::size_t(j)].cast<double>() - mean;
      cov += d * d.transpose();
    }
    cov /= double(nb.size());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    const Eigen::Vector3d l = es.eigenvalues().cwiseMax(0.0);
    if (!(l.sum() > 0)) continue;
    ASSERT_TRUE(got.normal[i].allFinite()) << i;
    ++compared;
    const double scale = l[2];
    EXPECT_NEAR(got.curvature[i], l[0] / l.sum(), 2e-4) << i;
    EXPECT_NEAR(spread[i], l[1] / l[2], 2e-3) << i;
    // Directions only where their eigenvalue is separated (else any vector of the plane is right).
    if ((l[1] - l[0]) / scale > 1e-2 && std::abs(got.normal[i].cast<double>().dot(es.eigenvectors().col(0))) < 0.9995)
      ++normal_off;
    if ((l[2] - l[1]) / scale > 1e-2)
      EXPECT_GT(std::abs(axis[i].cast<double>().dot(es.eigenvectors().col(2))), 0.9995) << i;
    EXPECT_GE(got.normal[i].dot(-scan.points[i]), 0.0f) << i;  // faces the sensor
  }
  EXPECT_GT(compared, scan.points.size() / 3);  // the rest is sky (no return)
  EXPECT_EQ(normal_off, 0u);
}
