#pragma once
// Neighbourhoods shared by normals, region growing and the density filter.
//
// Two ways to find the k nearest neighbours of every point:
//  - organized input (a range image, HEIGHT > 1): search a small pixel window around the point.
//    A spinning LiDAR puts 3D neighbours next to each other in the image, so this is O(window) per
//    point with no tree to build; it differs from the true kNN only where the window is too small
//    for the local point spacing (far, sparse points), and there the max_distance cut keeps the
//    neighbourhood local instead of reaching across the scene.
//  - anything else: a nanoflann k-d tree (exact kNN, PCL's setKSearch semantics).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace trussseg {

/// Fixed-stride neighbour lists. Point i's neighbours are index[i*k .. i*k + count[i]); the point
/// itself is included and first, as in PCL's k search. The others are in increasing distance from
/// the k-d tree and in no particular order from the range image: every user needs the set alone.
struct NeighbourLists {
  int k = 0;
  std::vector<std::int32_t> index;
  std::vector<std::uint16_t> count;
  std::span<const std::int32_t> of(std::size_t i) const {
    return {index.data() + i * std::size_t(k), count[i]};
  }
  /// of(i) without its leading entry when that is i itself: for the loops that a point's own
  /// entry cannot change (it is a k-th of their work). Tested, so lists built by hand stay valid.
  std::span<const std::int32_t> others(std::size_t i) const {
    const std::span<const std::int32_t> all = of(i);
    return !all.empty() && all[0] == std::int32_t(i) ? all.subspan(1) : all;
  }
};

/// Range-image window search parameters.
struct RangeImageWindow {
  /// Half-size of the pixel window (3 -> 7x7 pixels). With an OS1-128 (0.35 deg rows, 0.7 deg
  /// columns at 512 columns) a 7x7 window spans about 1.2 x 2.5 deg, which holds the 10 nearest
  /// neighbours of any surface point that is not seen at a grazing angle.
  int half_window = 3;
  /// A window point farther than this from the centre is not a neighbour (m). 0.5 m matches the
  /// coarse step's RANSAC threshold: nothing farther belongs to the same local surface patch.
  float max_distance = 0.5f;
  /// Columns wrap around (a 360 deg scan: column 0 is next to column width-1).
  bool wrap_columns = true;
  /// Search only this many pixels of the window, the angularly nearest to the centre (0 = the
  /// whole window). The angular pitch of rows and columns is measured from the ray directions of
  /// the image itself; an OS1-128 at 512 columns has rows twice as close as columns (0.35 against
  /// 0.70 deg), so in a 5x5 window the 14 nearest are rows +-2 by columns +-1, and the next ones
  /// (columns +-2) are twice as far. Rays that far apart belong to another surface more often
  /// than to the same one.
  int max_candidates = 0;
};

/// True when (width, height) describe an organized cloud of points.size() points.
inline bool is_organized_layout(std::size_t size, int width, int height) {
  return width > 0 && height > 1 && std::size_t(width) * std::size_t(height) == size;
}

/// k nearest neighbours in a range-image window. Only points with a finite position and (if mask
/// is not empty) mask[i] != 0 are queried and used as neighbours; others get count 0.
NeighbourLists knn_range_image(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask,
                               int width, int height, int k, const RangeImageWindow& window = {});

/// Exact k nearest neighbours through a k-d tree over the selected points (same selection rule).
NeighbourLists knn_kdtree(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask, int k);

/// A k-d tree over the selected points of a cloud (indices refer to the full cloud).
class KdTree {
 public:
  KdTree(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask = {});
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;
  std::size_t size() const;
  /// Up to k nearest (cloud indices, ascending distance); returns how many were found.
  std::size_t knn(const Eigen::Vector3f& query, int k, std::int32_t* out_index, float* out_dist2) const;
  /// Points within `radius` of query (cloud indices, unordered).
  void radius(const Eigen::Vector3f& query, float radius, std::vector<std::int32_t>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trussseg
