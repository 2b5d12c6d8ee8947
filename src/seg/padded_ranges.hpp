#pragma once
// The range image of an organized cloud, padded with NaN: what the mixed-pixel filter and the
// range smoothing test their window pairs on, without bounds tests.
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

}  // namespace trussseg::detail
