#pragma once
// RANSAC plane fit (PCL SACSegmentation with SACMODEL_PLANE and SAC_RANSAC): a fixed number of
// 3-point hypotheses, the one with the most inliers wins, then a least-squares refit on its inliers
// (PCL's setOptimizeCoefficients(true)).
#include <Eigen/Core>
#include <cstdint>
#include <span>

namespace trussseg {

struct RansacPlaneConfig {
  /// Point-to-plane distance below which a point is an inlier (m). Paper: 0.5 m.
  float distance_threshold = 0.5f;
  /// Hypotheses drawn (fixed, not adaptive, so runs are repeatable and cost is bounded). 1000 is
  /// ample: with 30 % ground voxels the chance of never drawing 3 ground points is 0.973^1000 ~ 1e-12.
  int iterations = 1000;
  /// Seed of the hypothesis sampler; the same seed and input give the same plane on every machine.
  std::uint64_t seed = 42;
  /// Hypotheses are scored on at most this many points (evenly strided); 0 = all points. Scoring
  /// dominates the cost, and a 2000-point sample ranks hypotheses almost exactly like the full set.
  int score_sample = 0;
  /// Least-squares refit on the inliers of the best hypothesis.
  bool refine = true;

  bool operator==(const RansacPlaneConfig&) const = default;
};

struct PlaneFit {
  /// n.x + d = 0 with |n| = 1, oriented so the origin (the sensor) has n.0 + d >= 0.
  Eigen::Vector4f plane = Eigen::Vector4f(0, 0, 1, 0);
  std::size_t inliers = 0;  ///< inliers of the final plane among the input points
  bool found = false;       ///< false for fewer than 3 finite points or only degenerate samples
};

/// Throws InputError for a non-positive threshold or iteration count.
PlaneFit fit_plane_ransac(std::span<const Eigen::Vector3f> points, const RansacPlaneConfig& config = {});

/// Least-squares plane (smallest principal axis) through the points; found = false if < 3 points.
PlaneFit fit_plane_least_squares(std::span<const Eigen::Vector3f> points);

/// Moves a consensus plane onto the densest layer of its inliers. Maximum consensus with a thick
/// slab (0.5 m) lets the plane drift towards whatever stands on the ground, and the least-squares
/// refit keeps part of that drift (10-15 cm in the crossed-test scenes). The ground is the densest
/// layer of the slab: histogram the signed distances of the points within `threshold` (2 cm bins),
/// shift the plane to the peak, then refit by least squares on the points within `band` of it, twice.
PlaneFit refine_plane_to_densest_layer(std::span<const Eigen::Vector3f> points, const Eigen::Vector4f& plane,
                                       float threshold, float band = 0.08f);

/// Signed distance of p to the plane.
inline float plane_distance(const Eigen::Vector4f& plane, const Eigen::Vector3f& p) {
  return plane.head<3>().dot(p) + plane[3];
}

}  // namespace trussseg
