#pragma once
// Training scenes (paper section 6.1.2): loose parallelepipeds of random size and pose around a
// fixed sensor, some standing, some lying, some leaning, so that a learned model sees bars in
// every orientation rather than one structure's grid.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "trussseg/sim/bar.hpp"
#include "trussseg/sim/heightfield.hpp"
#include "trussseg/sim/mesh.hpp"
#include "trussseg/sim/random.hpp"

namespace trussseg {

struct RandomBarsParams {
  int count_min = 15, count_max = 30;        ///< bars per scene (inclusive)
  float length_min = 1.0f, length_max = 6.0f; ///< bar length (m)
  float width_min = 0.1f, width_max = 0.3f;   ///< section side (m)
  /// Horizontal distance of a bar's foot (or centre, for lying bars) from the sensor (m).
  float distance_min = 1.0f, distance_max = 15.0f;
  /// Lying bars rest on the ground or float up to this height above it (m), like the top chords
  /// of a structure seen from below.
  float max_elevation = 3.0f;
  /// Lying bars that rest on the ground touch it: the lowest edge of their section sits on the
  /// highest of the ground under both ends and the middle (no roughness margin), and half of them
  /// lie face down, as the bottom chords of a structure on its pad do. Off: a 5 cm gap and any
  /// spin about the axis (the `train` scene's bars).
  bool ground_contact = false;
  /// Half-side of a square of flat ground (height 0) centred on the sensor (m), blending into the
  /// undulation as the pad under a structure does; 0 = none. A sensor inside a lattice sees the
  /// flat pad, not undulating ground.
  float flat_pad = 0.0f;
  BarProfile profile = BarProfile::Box;
  LabelMode labels = LabelMode::Face;
};

void validate_random_bars_params(const RandomBarsParams& p, const std::string& what);

/// Draws the bars on `ground` around `sensor` (each keeps `clearance` + its half-diagonal from
/// the sensor), appends their meshes with labels from `first_label` and returns the bars.
std::vector<Bar> add_random_bars(TriangleMesh& mesh, const RandomBarsParams& p, const Heightfield& ground,
                                 const Eigen::Vector3f& sensor, float clearance, std::uint32_t first_label,
                                 Rng& rng);

/// Distance from point q to the segment a-b.
float point_segment_distance(const Eigen::Vector3f& q, const Eigen::Vector3f& a, const Eigen::Vector3f& b);

}  // namespace trussseg
