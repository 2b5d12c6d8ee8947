#pragma once
// One straight bar: its cross-section and the labelled, closed, outward-facing mesh of its prism.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "trussseg/sim/mesh.hpp"

namespace trussseg {

enum class BarProfile {
  Box,    ///< square section width x width (a closed box: 4 sides + 2 end caps)
  Tube,   ///< round section of diameter width, approximated by a regular polygon
  Angle,  ///< L-angle: two legs of width x thickness sharing one edge, inside the width x width square
  IBeam,  ///< I/H section: two flanges of width x thickness joined by a web of thickness, in the width x width square
  Channel,  ///< C (U) channel: a web of width x thickness and two flanges of width x thickness, in the square
};

/// How labels are handed out to the triangles of the structure.
enum class LabelMode {
  Face,  ///< every planar face of every bar its own id (box: 6, tube: sides + 2, angle: 8 per bar)
  Bar,   ///< one id per bar
};

/// Parse "box" | "tube" | "angle" | "ibeam" | "channel"; throws InputError naming `what` (an option or a file key).
BarProfile parse_bar_profile(const std::string& name, const std::string& what);
/// Parse "face" | "bar"; throws InputError naming `what`.
LabelMode parse_label_mode(const std::string& name, const std::string& what);
const char* to_string(BarProfile p);
const char* to_string(LabelMode m);

struct BarSection {
  BarProfile profile = BarProfile::Box;
  /// Side of the square section, or the tube's diameter, or the angle's leg width (m). 0.15 m is
  /// the paper's bar width for its synthetic structures.
  float width = 0.15f;
  /// Angle, I-beam and channel profiles: leg, flange and web thickness (m). 12 mm is a common
  /// rolled-steel angle.
  float thickness = 0.012f;
  /// Tube profile only: sides of the polygon standing in for the circle. 12 keeps the deviation
  /// from a true circle at 1.7 % of the radius (1.3 mm for 0.15 m) at 14 faces per bar.
  int tube_sides = 12;
};

/// A bar as a segment with the half-width of its section, for clearance checks.
struct BarSegment {
  Eigen::Vector3f a, b;
  float half_width = 0.075f;
};

/// Whether the profile is open (angle, I-beam, channel): made of plates of `thickness`.
bool profile_has_thickness(BarProfile p);

/// Faces (and so labels in LabelMode::Face) one bar of this section has (box 6, tube sides + 2,
/// angle 8, I-beam 14, channel 10).
std::uint32_t faces_per_bar(const BarSection& section);

/// A bar as built: its axis runs from `a` to `b`; `side` is a unit vector perpendicular to the
/// axis along which the section's first pair of sides (box) or the angle's first leg points.
struct Bar {
  Eigen::Vector3f a{0, 0, 0}, b{1, 0, 0};
  Eigen::Vector3f side{0, 1, 0};
  BarSection section;
  std::uint32_t first_label = 1;  ///< labels first_label .. first_label + label_count - 1
  std::uint32_t label_count = 1;
};

/// Unit vector perpendicular to b - a, as close as possible to `hint` (falls back to another axis
/// if the hint is parallel to the bar).
Eigen::Vector3f bar_side(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& hint);

/// Appends the closed prism of `bar` (outward normals, counter-clockwise) to `mesh`, with labels
/// from bar.first_label on: one per face in LabelMode::Face, bar.first_label for all in Bar mode.
/// Sets bar.label_count. Returns the next free label.
std::uint32_t append_bar_mesh(TriangleMesh& mesh, Bar& bar, LabelMode mode);

}  // namespace trussseg
