#pragma once
// The analytical segmenter (paper §5) and the project's improved mode.
//
// Paper pipeline (the paper modes' values are those of the authors' published implementation,
// checked against it point by point: docs/results/peer-rs-seg.md):
//  1. coarse: voxel grid (leaf 0.15 m, centroids) -> RANSAC plane (0.8 m) on the voxels; every
//     input point within the threshold of the plane is coarse ground, every other point is structure;
//  2. fine (on the coarse ground only, or on everything without the coarse step): PCA normals
//     (30 nearest points of the whole cloud), region growing (20 nearest within the domain, each
//     candidate's normal within 25 deg of the region seed's), and each region's eigen test (ratio /
//     magnitude / hybrid, cluster_checks.hpp); accepted regions join the structure;
//  3. density: structure points with fewer than 10 other points (of any class) within 0.25 m
//     become background.
//
// Improved mode (shape_classifier = true) keeps the coarse decision as the default but lets the
// regions overrule it, because the paper's failures are failures of the slab:
//  - any region wider than support_min_width and planar is a support surface (ground outside the
//    RANSAC slab on sloped terrain, walls, plates): background, wherever it lies;
//  - a planar region no wider than bar_max_width is a bar face: structure, wherever it lies (this
//    recovers the stubs inside the slab without trusting misaligned eigenvectors of partial stubs);
//  - points in no region keep the coarse decision, refined by a neighbour vote;
//  - the density threshold can fall with range^2 (density_filter.hpp), so sparse far bars survive;
//    the tuned preset only drops isolated returns, the regions having decided the rest;
//  - organized scans are segmented on every second row (row_step), the rows between taking the
//    decision of their nearest segmented pixel: half the work, a square 0.7 deg grid on an OS1-128.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "trussseg/seg/analytical_config.hpp"
#include "trussseg/seg/cluster_checks.hpp"

namespace trussseg {

struct StageTimings {
  /// rows_ms: row_step > 1 only, taking the segmented rows out and labelling the rows between.
  double voxel_ms = 0, ransac_ms = 0, coarse_ms = 0, normals_ms = 0, region_growing_ms = 0, clusters_ms = 0,
         density_ms = 0, rows_ms = 0, total_ms = 0;
  /// (name, ms) in pipeline order, for printing.
  std::vector<std::pair<std::string, double>> stages() const {
    return {{"voxel", voxel_ms},   {"ransac", ransac_ms},   {"coarse", coarse_ms},   {"normals", normals_ms},
            {"region_growing", region_growing_ms}, {"clusters", clusters_ms}, {"density", density_ms},
            {"rows", rows_ms},
            {"total", total_ms}};
  }
};

struct AnalyticalResult {
  std::vector<std::uint8_t> pred;           ///< 1 structure, 0 background, per input point (NaN points -> 0)
  std::vector<std::uint8_t> coarse_ground;  ///< 1 where the coarse step called the point ground
  Eigen::Vector4f plane = Eigen::Vector4f(0, 0, 1, 0);  ///< support plane n.x + d = 0 (unit n; d >= 0)
  bool plane_found = false;
  std::vector<ClusterReport> clusters;      ///< every region the fine step tested
  std::vector<std::int32_t> region;         ///< per point: index into clusters, -1 if in none
  StageTimings timings;
};

class AnalyticalSegmenter {
 public:
  /// Validates the config (InputError naming the key).
  explicit AnalyticalSegmenter(AnalyticalConfig config);
  const AnalyticalConfig& config() const { return config_; }
  /// width * height == points.size() and height > 1 -> organized range-image neighbourhoods; else
  /// k-d tree. Width and height take PointCloud's type; the pipeline indexes points with int32, so
  /// a cloud of more than 2^31 - 1 points is an InputError. Thread-safe and reusable: it keeps no
  /// state between calls.
  AnalyticalResult segment(std::span<const Eigen::Vector3f> points, std::uint32_t width = 0,
                           std::uint32_t height = 0) const;

 private:
  AnalyticalConfig config_;
};

}  // namespace trussseg
