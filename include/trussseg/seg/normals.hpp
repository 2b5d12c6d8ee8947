#pragma once
// Surface normals and curvature by PCA of each point's neighbourhood. Shared by the analytical
// method (region growing) and the learned methods (input features N and C), so that both see the
// same geometry.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "trussseg/seg/neighbourhood.hpp"

namespace trussseg {

struct NormalsConfig {
  int k = 10;  ///< neighbours used for the covariance, the point included (PCL's setKSearch in the paper)
  /// For organized input: half-size of the range-image window searched for the k neighbours.
  int window = 3;
  /// Organized input: a window point farther than this from the centre is not a neighbour (m).
  float max_distance = 0.5f;
  /// Organized input: columns wrap around (360 deg spinning LiDAR). Harmless for other organized
  /// clouds because max_distance rejects the far side of the image.
  bool wrap_columns = true;
  /// Organized input: search only the this many angularly nearest pixels of the window (0 = all);
  /// see RangeImageWindow::max_candidates.
  int window_candidates = 0;
  /// Normals are flipped to face this point (the sensor; PCL's default viewpoint is the origin).
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();

  bool operator==(const NormalsConfig&) const = default;
};

struct Normals {
  std::vector<Eigen::Vector3f> normal;  ///< unit, oriented towards the sensor (origin); NaN if undefined
  std::vector<float> curvature;         ///< λ0 / (λ0 + λ1 + λ2), λ0 smallest; NaN if undefined
};

/// width/height > 0 and width*height == points.size() selects the range-image neighbourhood;
/// otherwise a k-d tree. NaN points get NaN normal and curvature, and so does a point with fewer
/// than 3 neighbours (no plane is defined).
Normals estimate_normals(std::span<const Eigen::Vector3f> points, const NormalsConfig& config = {},
                         int width = 0, int height = 0);

/// Same, restricted to the points with mask[i] != 0: only those are estimated and only those serve
/// as neighbours (the analytical method's fine step runs on the coarse ground alone). An empty mask
/// selects every point.
Normals estimate_normals(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask,
                         const NormalsConfig& config, int width, int height);

/// The neighbour lists estimate_normals() would use (for callers that reuse them, e.g. region growing).
NeighbourLists normal_neighbourhoods(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask,
                                     const NormalsConfig& config, int width, int height);

/// Normals and curvature from given neighbour lists. If `spread_ratio` is given it receives λ1/λ2 of
/// each neighbourhood (NaN where undefined): near 0 the neighbours lie on a line (one scan ring seen
/// far away, a one-column-wide bar) and the normal is any direction around that line. `main_axis`
/// receives the eigenvector of λ2 (the line's direction there).
Normals normals_from_neighbourhoods(std::span<const Eigen::Vector3f> points, const NeighbourLists& lists,
                                    const Eigen::Vector3f& viewpoint = Eigen::Vector3f::Zero(),
                                    std::vector<float>* spread_ratio = nullptr,
                                    std::vector<Eigen::Vector3f>* main_axis = nullptr);

}  // namespace trussseg
