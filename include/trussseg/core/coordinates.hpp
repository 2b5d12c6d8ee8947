#pragma once
// The valid coordinate range of a point cloud.
#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string>

namespace trussseg {

/// The valid coordinate range (m): a LiDAR scan's points lie within a few hundred metres of its
/// sensor (the frame of a dataset's scans) or of a site's origin. Farther finite values come from
/// a corrupt file or another unit, and would overflow grid indices; the method and the commands
/// refuse them.
inline constexpr float kMaxCoordinate = 1e6f;

/// Index of the first point with a finite coordinate beyond +-kMaxCoordinate, or points.size().
std::size_t first_out_of_range(std::span<const Eigen::Vector3f> points);

/// Throws InputError "point I has a coordinate beyond +-1e6 m (x = V): ..." unless every finite
/// coordinate is within range (NaN and +-Inf are no-return rays, ignored by every stage).
void require_coordinates_in_range(std::span<const Eigen::Vector3f> points);

/// Throws require_coordinates_in_range's InputError for coordinate `axis` (0 = x) of point `point`
/// ("WHAT: point ..." when `what` is given).
[[noreturn]] void throw_out_of_range(std::size_t point, int axis, double value, const std::string& what = "");

/// True if every coordinate of `p` is finite and within +-kMaxCoordinate.
bool within_coordinate_range(const Eigen::Vector3f& p);

/// Throws InputError "WHAT (x, y, z) is beyond +-1e6 m ..." unless within_coordinate_range(p): the
/// one check of a sensor position or scene point before a ray is cast (Embree asserts, and aborts,
/// on a ray origin beyond about 1.8e18).
void require_position_in_range(const Eigen::Vector3f& p, const char* what);

}  // namespace trussseg
