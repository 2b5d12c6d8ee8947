#pragma once
// A simulated outdoor scene: terrain, trees and one lattice structure, as one labelled mesh plus
// what the sensor-pose sampler needs to keep the sensor clear of the bars and above the ground.
//
// Contract between the scene builder (scene.cpp, truss.cpp, terrain.cpp, trees.cpp) and the dataset
// generator (dataset.cpp): build_scene() is a pure function of (spec, seed).
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <optional>

#include "trussseg/sim/bar.hpp"
#include "trussseg/sim/heightfield.hpp"
#include "trussseg/sim/mesh.hpp"
#include "trussseg/sim/random_bars.hpp"
#include "trussseg/sim/terrain.hpp"
#include "trussseg/sim/trees.hpp"
#include "trussseg/sim/truss.hpp"

namespace trussseg {

// BarSegment (a bar as a segment with the half-width of its section) lives in bar.hpp and
// Heightfield (terrain height on a regular grid) in heightfield.hpp; both come with this header.

/// How sensor poses are drawn for each scan.
enum class SensorPlacement {
  InsideStructure,  ///< test scenes: random position inside the structure's bounding box, random 3D orientation
  Fixed,            ///< train scenes: fixed position, random orientation; the scene is re-drawn per scan
};

struct Scene {
  TriangleMesh mesh;                    ///< label 0 = terrain and trees, k > 0 = bar face (or bar) id
  Heightfield terrain;
  std::vector<BarSegment> bars;         ///< every structural element (also the random "bars" of train scenes)
  Eigen::AlignedBox3f structure_bounds; ///< axis-aligned bounds of all bars
  std::uint32_t label_count = 0;        ///< largest label used
  /// SensorPlacement::Fixed: this scene's sensor position (fixed_sensor_position, with its height
  /// drawn from fixed_sensor_height when that is set); the random bars keep clear of it.
  Eigen::Vector3f fixed_sensor{0, 0, 1.5f};
};

/// A scene description parsed from YAML or a built-in preset. The scene builder owns and documents
/// the full set of fields (truss, terrain, trees, train-scene bar ranges); the dataset generator only
/// relies on the members below.
struct SceneSpec {
  std::string name;                                 ///< preset name or file stem
  SensorPlacement placement = SensorPlacement::InsideStructure;
  Eigen::Vector3f fixed_sensor_position{0, 0, 1.5f};  ///< for SensorPlacement::Fixed (scene frame)
  /// Fixed placement: if set, the sensor's z is drawn per scene uniformly from [min, max] (scene
  /// frame) instead of fixed_sensor_position.z(), so that training sees bars from above as well.
  std::optional<Eigen::Vector2f> fixed_sensor_height;
  bool redraw_per_scan = false;                     ///< train scenes: new random scene for every scan
  float sensor_clearance = 0.3f;                    ///< min distance from the sensor to any bar surface (m)
  float sensor_min_height = 0.5f;                   ///< min height of the sensor above the terrain (m)
  // Builder fields (documented with their defaults in configs/scenes/*.yaml). Exactly one of
  // `structure` and `random_bars` is set.
  std::optional<TrussParams> structure;        ///< a lattice structure centred on x = y = 0, on the ground
  std::optional<RandomBarsParams> random_bars; ///< train scenes: loose bars around the fixed sensor
  TerrainParams terrain;
  TreeParams trees;
};

/// Built-in presets: "ortho-test", "crossed-test", "train", and "family-N" (N: digits): ortho-test's
/// world around the structure family's member of seed N (truss_family.hpp). Anything else is a
/// YAML file path.
/// Throws InputError naming the file/preset and the problem.
SceneSpec load_scene_spec(const std::string& preset_or_path);
/// Parses scene YAML text; `source` (a file name or preset name) starts every error message.
SceneSpec parse_scene_spec(const std::string& yaml_text, const std::string& source);
/// The spec as JSON (recorded in dataset.json so a dataset documents its own scene).
std::string scene_spec_json(const SceneSpec& spec);
/// A pure function of (spec, seed): the same arguments give the same mesh on every machine.
Scene build_scene(const SceneSpec& spec, std::uint64_t seed);

}  // namespace trussseg
