#pragma once
// Radius outlier removal (PCL RadiusOutlierRemoval): a selected point with fewer than
// min_neighbours other selected points (or other points of any kind, count_all) within `radius` is
// deselected. Optionally range-aware.
//
// Why range-aware: a spinning LiDAR's returns on a surface thin out with range ρ as 1/ρ², so a fixed
// count that suits 3 m wipes out every bar beyond ~10 m. With reference_range ρ0 > 0 the required
// count becomes max(min_floor, ceil(min_neighbours · (ρ0/ρ)²)) for ρ > ρ0, unchanged for ρ <= ρ0.
// Neighbours are counted exactly (a hash grid of cell = radius), so the organized and unorganized
// inputs give identical results.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace trussseg {

struct DensityFilterConfig {
  float radius = 0.25f;      ///< search radius (m). Paper: 0.25 m.
  int min_neighbours = 10;   ///< other points needed within radius (at ρ <= reference_range). Paper: 10.
  /// Range (m) up to which min_neighbours applies in full; 0 = fixed threshold (paper).
  float reference_range = 0.0f;
  /// Lowest required count at long range (range-aware mode only).
  int min_floor = 2;
  /// Sensor position for the range (sensor frame: the origin).
  Eigen::Vector3f sensor = Eigen::Vector3f::Zero();
  /// Count every finite point of the cloud within the radius, not only the kept ones: what PCL's
  /// RadiusOutlierRemoval does when given indices (it searches the whole input cloud), and so what
  /// the paper authors' code does. A bar foot standing in the ground then keeps its neighbours.
  bool count_all = false;

  bool operator==(const DensityFilterConfig&) const = default;
};

/// Required neighbour count for a point at range rho.
int required_neighbours(const DensityFilterConfig& config, float rho);

struct NeighbourLists;

/// Clears keep[i] for sparse points among those with keep[i] != 0 (non-finite points are cleared).
/// `hint` (optional) are neighbour lists over a superset of the kept points, e.g. the normals' kNN:
/// a point whose listed neighbours already include enough kept points within the radius is settled
/// without the exact count, which only the remaining points pay for. The result is the same.
/// `present` (optional, one per point): points with present[i] == 0 are treated as no-return rays,
/// cleared and never counted (count_all), as if they were NaN; the analytical segmenter's
/// mixed-pixel filter takes points out this way without copying the cloud.
/// Throws InputError for a non-positive radius, negative counts or a size mismatch.
void density_filter(std::span<const Eigen::Vector3f> points, std::vector<std::uint8_t>& keep,
                    const DensityFilterConfig& config = {}, const NeighbourLists* hint = nullptr,
                    std::span<const std::uint8_t> present = {});

/// Number of other selected points within radius of each selected point (of those with query[i]
/// != 0 if query is given), counted up to `cap`; 0 elsewhere. Exposed for tests and diagnostics.
std::vector<int> count_neighbours(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> selected,
                                  float radius, int cap, std::span<const std::uint8_t> query = {});

}  // namespace trussseg
