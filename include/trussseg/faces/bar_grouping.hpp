#pragma once
// Faces of one scan grouped into bars: the faces a robot may grip together.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "trussseg/faces/face.hpp"

namespace trussseg {

/// A bar as the faces seen of it. A box bar gives up to four faces with parallel axes and
/// perpendicular normals, an L-angle the faces of its two legs (perpendicular as well), a round
/// tube one Curved face; a bar of one seen face is a bar all the same.
struct BarInstance {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();  ///< mean of its faces' centres, point-weighted
  Eigen::Vector3f axis = Eigen::Vector3f::UnitX();   ///< unit; the largest face's axis
  float length = 0;                                  ///< extent of its faces along the axis (m)
  std::uint32_t points = 0;
  std::vector<std::int32_t> faces;  ///< indices into the scan's faces
};

struct BarGroupingConfig {
  /// Faces of one bar run parallel: axes within this angle (deg). A box face's axis from 50 points
  /// scatters by a degree or two; 10 keeps braces meeting a chord at 30-60 deg apart.
  float max_axis_angle_deg = 10.0f;
  /// ... and face different ways: normals at least this far apart (deg). Box and angle faces meet
  /// at 90 deg; coplanar faces of two bars side by side (0 deg) are two bars.
  float min_normal_angle_deg = 45.0f;
  /// ... and lie close across the axis: face centres at most this x the wider face apart (the
  /// faces of a box are 0.71 widths apart, those of neighbouring parallel bars a bar length).
  float max_centre_offset = 1.2f;
  bool operator==(const BarGroupingConfig&) const = default;
};

/// Joins the faces of each adjacent pair (`adjacent`: faces whose points touch in the scan) that
/// pass the tests above into bars (union-find, so linear in faces and pairs). Sets every face's
/// `bar` and returns the bars.
std::vector<BarInstance> group_faces_into_bars(std::span<Face> faces,
                                               std::span<const std::pair<std::int32_t, std::int32_t>> adjacent,
                                               const BarGroupingConfig& config = {});

}  // namespace trussseg
