#pragma once
// Ouster sensors measure each row (beam) at its own azimuth offset. The driver can publish a scan
// in that order, *staggered*: row u's column v is `pixel_shift_by_row[u]` columns away from where a
// destaggered image (every column one azimuth, as the simulator writes it) has it. The points are
// right either way; only their places in the grid differ, and both methods read grid
// neighbourhoods. Destaggering is a permutation of the points, undone exactly on the decisions.
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "trussseg/core/point_cloud.hpp"

namespace trussseg {

/// For each destaggered index, the staggered index it comes from: Ouster's destagger (row u moved
/// `shifts[u]` columns to the right, wrapping), so destaggered[u][(v + shift) mod W] is
/// staggered[u][v]. `shifts` holds one value per row or a pattern repeated down the rows (its length
/// dividing `height`; an OS1 at 1024 columns: 12, 4, -4, -12). InputError "pixel_shift_by_row: ..."
/// for an empty list, a length that does not divide the rows, or an unorganized cloud (height 1).
std::vector<std::size_t> destagger_order(std::uint32_t width, std::uint32_t height, std::span<const int> shifts);

/// The cloud with every field's points in destaggered order (`order` from destagger_order).
PointCloud permuted(const PointCloud& cloud, std::span<const std::size_t> order);

/// Per-point values in destaggered order: out[i] = values[order[i]] (positions, masks).
/// std::logic_error when `values` is not one per point of `order`.
template <typename T>
std::vector<T> permuted(std::span<const T> values, std::span<const std::size_t> order) {
  if (values.size() != order.size()) throw std::logic_error("permuted: values are not one per point of the order");
  std::vector<T> out(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) out[i] = values[order[i]];
  return out;
}

/// Per-point values of the destaggered cloud back in the staggered order: out[order[i]] = values[i].
/// std::logic_error when `values` is not one per point of `order`.
template <typename T>
std::vector<T> unpermuted(const std::vector<T>& values, std::span<const std::size_t> order) {
  if (values.size() != order.size()) throw std::logic_error("unpermuted: values are not one per point of the order");
  std::vector<T> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) out[order[i]] = values[i];
  return out;
}

}  // namespace trussseg
