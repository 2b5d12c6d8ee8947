#pragma once
// One attachable bar face as a robot plans on it: a plane with an oriented rectangle on it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>

namespace trussseg {

/// How a face's surface is shaped. A box bar shows up to four planar faces and an L-angle two or
/// four (the outer and inner sides of its legs); a round tube is one smooth surface, which region
/// growing keeps whole: it is fitted like a face (its tangent plane at the seen middle, width =
/// the chord seen) and marked Curved (face_instances.hpp: its points' normals spread), so a
/// planner grips it as a tube, not as a flat face.
enum class FaceShape : std::uint8_t { Planar = 0, Curved = 1 };

struct Face {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();  ///< middle of the rectangle, on the plane
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ(); ///< unit, towards the sensor that saw it
  Eigen::Vector3f axis = Eigen::Vector3f::UnitX();   ///< unit, in the plane, along the length
  float width = 0;     ///< across the axis (m): sqrt(12) x the points' spread, less the beam footprint (FaceFitConfig)
  float length = 0;    ///< along the axis (m): the extent seen
  float residual = 0;  ///< RMS point-to-plane distance (m)
  std::uint32_t points = 0;
  std::int32_t bar = -1;  ///< index into the scan's bars, -1 if none
  FaceShape shape = FaceShape::Planar;

  /// The unit vector across the face: normal x axis.
  Eigen::Vector3f across() const { return normal.cross(axis); }
  /// Plane n.x + d = 0.
  float offset() const { return -normal.dot(centre); }
};

struct FaceFitConfig {
  /// The beam's footprint widens what a face seems: a beam half on the face returns from its
  /// centre, beyond the edge. The width is the points' spread less footprint_share x the
  /// footprint at the face's range, exit_diameter + range x divergence (OS1-128 datasheet: 0.18
  /// deg FWHM, 1 cm at the window; 0 = no correction). footprint_share was chosen on validation
  /// scans (docs/results/faces.md).
  float beam_divergence_deg = 0.18f;
  float beam_exit_diameter = 0.01f;
  float footprint_share = 0.4f;
  bool operator==(const FaceFitConfig&) const = default;
};

/// Least-squares plane and principal axes of the points `indices` of `points` (all finite), the
/// normal turned towards `viewpoint` (the sensor). Fewer than 3 points give points < 3 and zero sizes.
/// `rough`: the width from the standard deviation (sqrt(12) sigma, no percentiles), for the
/// intermediate fits of the instance step.
Face fit_face(std::span<const Eigen::Vector3f> points, std::span<const std::int32_t> indices,
              const Eigen::Vector3f& viewpoint = Eigen::Vector3f::Zero(), const FaceFitConfig& config = {},
              bool rough = false);

}  // namespace trussseg
