#include <gtest/gtest.h>

#include <cmath>

#include "trussseg/core/error.hpp"
#include "trussseg/sim/pose_sampler.hpp"

using namespace trussseg;

namespace {

// Exact distance from p to the surface of a square-section box bar along x from (0,0,0) to (L,0,0),
// rolled by `roll` about its axis (outside points only).
double box_bar_distance(const Eigen::Vector3d& p, double L, double half, double roll) {
  const double c = std::cos(roll), s = std::sin(roll);
  const Eigen::Vector3d q(p.x(), c * p.y() + s * p.z(), -s * p.y() + c * p.z());
  const Eigen::Vector3d d(std::max({0.0, -q.x(), q.x() - L}), std::max(0.0, std::abs(q.y()) - half),
                          std::max(0.0, std::abs(q.z()) - half));
  return d.norm();
}

// Two crossing bars over flat ground at z = 0.
Scene two_bar_scene() {
  Scene s;
  s.bars.push_back({{-2, 0, 2}, {2, 0, 2}, 0.1f});
  s.bars.push_back({{0, -2, 0}, {0, -2, 4}, 0.1f});
  s.terrain.origin = {-10, -10};
  s.terrain.cell = 20;
  s.terrain.nx = s.terrain.ny = 2;
  s.terrain.z = {0, 0, 0, 0};
  s.structure_bounds = Eigen::AlignedBox3f(Eigen::Vector3f(-2, -2, 0), Eigen::Vector3f(2, 2, 4));
  return s;
}

}  // namespace

TEST(PoseSampler, ScanSeedsDependOnSeedIndexAndStreamOnly) {
  EXPECT_EQ(scan_seed(1, 2, ScanStream::Pose), scan_seed(1, 2, ScanStream::Pose));
  EXPECT_NE(scan_seed(1, 2, ScanStream::Pose), scan_seed(1, 3, ScanStream::Pose));
  EXPECT_NE(scan_seed(1, 2, ScanStream::Pose), scan_seed(2, 2, ScanStream::Pose));
  EXPECT_NE(scan_seed(1, 2, ScanStream::Pose), scan_seed(1, 2, ScanStream::Noise));
  EXPECT_NE(shared_scene_seed(1), shared_scene_seed(2));
}

TEST(PoseSampler, RandomRotationsAreUniform) {
  SplitMix64 rng(11);
  const int n = 20000;
  Eigen::Vector3d mean_z = Eigen::Vector3d::Zero();
  double mean_zz = 0;
  int upper = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaternionf q = uniform_random_rotation(rng);
    ASSERT_NEAR(q.norm(), 1.0f, 1e-5f);
    ASSERT_GE(q.w(), 0.0f);
    const Eigen::Vector3d z = (q * Eigen::Vector3f::UnitZ()).cast<double>();
    mean_z += z;
    mean_zz += z.z() * z.z();
    upper += z.z() > 0.5 ? 1 : 0;
  }
  mean_z /= n;
  EXPECT_LT(mean_z.norm(), 0.03);
  EXPECT_NEAR(mean_zz / n, 1.0 / 3.0, 0.02);  // E[cos^2] over the sphere
  EXPECT_NEAR(double(upper) / n, 0.25, 0.015);  // cap above 60 deg latitude: (1 - 0.5) / 2
}

TEST(PoseSampler, BarDistanceBoundNeverExceedsTheTrueDistance) {
  SplitMix64 rng(3);
  const BarSegment bar{{0, 0, 0}, {3, 0, 0}, 0.1f};
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3f p(static_cast<float>(rng.uniform(-1, 4)), static_cast<float>(rng.uniform(-1, 1)),
                            static_cast<float>(rng.uniform(-1, 1)));
    const double roll = rng.uniform(0, 3.2);
    const double exact = box_bar_distance(p.cast<double>(), 3.0, 0.1, roll);
    if (exact <= 0) continue;
    const double bound = bar_surface_distance_lower_bound(bar, p);
    ASSERT_LE(bound, exact + 1e-5);
    // Beside the bar (not beyond its ends) the box lies between the circles of radius h and h*sqrt(2).
    if (p.x() >= 0 && p.x() <= 3) {
      ASSERT_GE(bound, exact - 0.1 * (std::sqrt(2.0) - 1.0) - 1e-5);
    }
  }
}

TEST(PoseSampler, InsidePosesKeepClearOfBarsAndGround) {
  const Scene scene = two_bar_scene();
  SceneSpec spec;
  spec.name = "two-bars";
  spec.sensor_clearance = 0.5f;
  spec.sensor_min_height = 1.0f;
  EXPECT_FALSE(sensor_position_allowed(spec, scene, {1, 0.2f, 2}));   // next to bar 0
  EXPECT_FALSE(sensor_position_allowed(spec, scene, {1, 1, 0.5f}));   // too low
  EXPECT_TRUE(sensor_position_allowed(spec, scene, {1, 1, 3}));
  for (std::uint64_t s = 0; s < 500; ++s) {
    const SensorPose pose = sample_sensor_pose(spec, scene, s);
    ASSERT_TRUE(scene.structure_bounds.contains(pose.position));
    ASSERT_GE(pose.position.z(), 1.0f);
    for (const auto& bar : scene.bars) ASSERT_GE(bar_surface_distance_lower_bound(bar, pose.position), 0.5f);
  }
  EXPECT_EQ(sample_sensor_pose(spec, scene, 9).position, sample_sensor_pose(spec, scene, 9).position);
  spec.sensor_clearance = 5.0f;  // nowhere inside is that far from both bars
  EXPECT_THROW(sample_sensor_pose(spec, scene, 1), InputError);
}

TEST(PoseSampler, FixedPoseStaysAboveTheGround) {
  Scene scene = two_bar_scene();
  SceneSpec spec;
  spec.placement = SensorPlacement::Fixed;
  scene.fixed_sensor = {1, 2, 1.5f};  // build_scene's copy of spec.fixed_sensor_position
  EXPECT_EQ(sample_sensor_pose(spec, scene, 4).position, Eigen::Vector3f(1, 2, 1.5f));
  scene.terrain.z = {3, 3, 3, 3};  // a mound higher than the fixed position
  EXPECT_FLOAT_EQ(sample_sensor_pose(spec, scene, 4).position.z(), 3.0f + spec.sensor_min_height);
  EXPECT_NE(sample_sensor_pose(spec, scene, 4).orientation.coeffs(), sample_sensor_pose(spec, scene, 5).orientation.coeffs());
}
