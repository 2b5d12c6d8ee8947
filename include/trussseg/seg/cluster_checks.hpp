#pragma once
// The fine step's test of a region: is it the stub of a bar that the coarse plane swallowed?
// Eigen-decomposition of the region's covariance, eigenvalues ascending (λ0 <= λ1 <= λ2):
//  - ratio:     λ1 / λ2 <= max_ratio. A bar face stub is long (along the bar) and narrow (the bar
//               width), so its middle-to-largest variance ratio is small; a ground patch is broad
//               (ratio near 1). The paper sets the threshold to bar width / RANSAC threshold =
//               0.15 / 0.5 = 0.3; we apply it to the eigenvalues (variances) as the paper's code does,
//               which for a uniform strip w x l gives (w/l)^2 = 0.09, i.e. a tolerant test.
//  - magnitude: extent along the main eigenvector (max - min projection) < max_extent. A stub can be
//               no longer than the coarse slab it was cut from (0.5 m for a bar normal to the plane).
//  - hybrid:    both.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace trussseg {

enum class ClusterCheck { Ratio, Magnitude, Hybrid };

struct ClusterCheckConfig {
  ClusterCheck check = ClusterCheck::Hybrid;
  float max_ratio = 0.3f;   ///< λ1/λ2 threshold (dimensionless). Paper: 0.3 = 0.15 m / 0.5 m.
  float max_extent = 0.5f;  ///< main-axis extent threshold (m). Paper: 0.5 m = the RANSAC threshold.

  bool operator==(const ClusterCheckConfig&) const = default;
};

struct ClusterReport {
  std::size_t size = 0;
  Eigen::Vector3f eigenvalues = Eigen::Vector3f::Zero();  ///< ascending (m^2)
  Eigen::Vector3f main_axis = Eigen::Vector3f::UnitX();   ///< eigenvector of the largest eigenvalue
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();      ///< eigenvector of the smallest eigenvalue
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  float extent = 0;  ///< max - min projection on main_axis (m)
  float ratio = 0;   ///< λ1 / λ2 (1 when λ2 = 0)
  bool ratio_ok = false, magnitude_ok = false, accepted = false;
  bool support = false;  ///< improved mode: judged a support surface (forced background)
};

/// Shape of the cluster made of points[indices] and the verdict of `config`.
ClusterReport check_cluster(std::span<const Eigen::Vector3f> points, std::span<const std::int32_t> indices,
                            const ClusterCheckConfig& config = {});

/// "ratio" | "magnitude" | "hybrid"; InputError otherwise (naming `key`).
ClusterCheck parse_cluster_check(std::string_view name, std::string_view key = "cluster_check");
const char* to_string(ClusterCheck c);

}  // namespace trussseg
