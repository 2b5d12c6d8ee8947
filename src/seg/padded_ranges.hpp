#pragma once
// Padded images of an organized cloud, NaN where there is no point: the ranges that the
// mixed-pixel filter and the range smoothing test their window pairs on, and the coordinates
// that the window kNN measures its distances in, without bounds tests.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace trussseg::detail {

/// |p| of each pixel of the width x height image, in an image padded by `pad` NaN pixels on every
/// side (row stride width + 2 pad); NaN where p is not finite or excluded[i] != 0 (empty: none).
/// |p| as Eigen's norm() sums it, sqrt(x x + (y y + z z)), in the widest vector lanes the
/// processor has.
std::vector<float> padded_ranges(std::span<const Eigen::Vector3f> points, int width, int height, int pad,
                                 std::span<const std::uint8_t> excluded);

/// One image row of n points (xyz: x y z per column) as coordinate arrays x, y, z and cloud
/// indices id (first + column), NaN and -1 where a point is not finite or mask[column] == 0
/// (mask null: every point selected). In the widest vector lanes the processor has.
void row_coordinates(const float* xyz, std::size_t n, const std::uint8_t* mask, std::int32_t first, float* x,
                     float* y, float* z, std::int32_t* id);

}  // namespace trussseg::detail
