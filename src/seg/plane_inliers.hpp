#pragma once
// The RANSAC plane fit's scoring loop (ransac_plane.cpp), in the widest vector lanes the
// processor has.
#include <cstddef>

namespace trussseg::detail {

/// How many of the n points (x[t], y[t], z[t]) lie within thr of the plane n.p + d = 0:
/// |nx x + (ny y + nz z) + d| <= thr, the sums in the order of Eigen's dot product.
std::size_t count_near_plane(const float* x, const float* y, const float* z, std::size_t n, float nx, float ny,
                             float nz, float d, float thr);

}  // namespace trussseg::detail
