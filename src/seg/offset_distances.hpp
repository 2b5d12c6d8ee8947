#pragma once
// Squared distances between the pixels of a structure-of-arrays image and the pixels a fixed
// offset away: the window searches' inner loop, in the widest vector lanes the processor has.
#include <cstddef>

namespace trussseg::detail {

/// d[i] = |p[i + offset] - p[i]|^2 for i in [0, n), p the points of the coordinate arrays x, y, z
/// (NaN coordinates give NaN). |a - b| and |b - a| are the same bits (a - b = -(b - a) exactly),
/// so one entry serves both points of a pair.
void offset_distances(const float* x, const float* y, const float* z, std::ptrdiff_t offset, std::size_t n,
                      float* d);

}  // namespace trussseg::detail
