#pragma once
// Where the simulated sensor stands for each scan, and the per-scan random streams.
//
// Every random choice of a dataset derives from (dataset seed, scan index, stream) alone, so a
// scan is the same whichever thread, shard or resumed run produces it.
#include <Eigen/Geometry>
#include <cstdint>

#include "trussseg/sim/scene.hpp"

namespace trussseg {

/// Independent streams of one scan.
enum class ScanStream : std::uint64_t { Scene = 1, Pose = 2, Noise = 3 };

/// SplitMix64 of (seed, index, stream): a well-mixed 64-bit seed for one stream of one scan.
std::uint64_t scan_seed(std::uint64_t seed, std::uint64_t index, ScanStream stream);

/// The seed of the one scene shared by all scans of a dataset whose scene is not re-drawn.
std::uint64_t shared_scene_seed(std::uint64_t seed);

/// A tiny counter-free generator (SplitMix64) with explicit conversions, so that poses are
/// identical on every machine and standard library.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  /// Uniform in [0, 1) from the top 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

/// The sensor's pose in the scene frame (sensor-to-scene): p_scene = orientation * p_sensor + position.
struct SensorPose {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();  ///< unit, w >= 0
  Eigen::Isometry3f transform() const;
};

/// Uniformly distributed rotation (Shoemake's method), with w >= 0 to make the sign canonical.
Eigen::Quaternionf uniform_random_rotation(SplitMix64& rng);

/// A lower bound of the distance from `p` to the surface of `bar` (negative inside): distance to
/// the axis segment minus half_width * sqrt(2), the radius of the circle around a square section.
/// Conservative whatever the section's roll about its axis.
float bar_surface_distance_lower_bound(const BarSegment& bar, const Eigen::Vector3f& p);

/// True if `p` keeps spec.sensor_clearance from every bar and spec.sensor_min_height above the terrain.
bool sensor_position_allowed(const SceneSpec& spec, const Scene& scene, const Eigen::Vector3f& p);

/// Draws the sensor pose of one scan from `seed` (use scan_seed(..., ScanStream::Pose)):
///  * InsideStructure: position uniform in scene.structure_bounds, rejected until
///    sensor_position_allowed() holds (up to 100000 draws, then InputError naming the scene);
///    orientation uniform over all rotations (a climbing robot holds its sensor at any angle).
///  * Fixed: position = scene.fixed_sensor (spec.fixed_sensor_position, its height drawn from
///    spec.fixed_sensor_height if set) in the scene frame, raised to
///    spec.sensor_min_height above the terrain if the ground at (x, y) is higher than that allows;
///    orientation uniform over all rotations as for test scenes, so that training sees every
///    orientation testing will.
SensorPose sample_sensor_pose(const SceneSpec& spec, const Scene& scene, std::uint64_t seed);

}  // namespace trussseg
