#include "trussseg/sim/pose_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "trussseg/core/error.hpp"

namespace trussseg {
namespace {

std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

std::uint64_t scan_seed(std::uint64_t seed, std::uint64_t index, ScanStream stream) {
  return mix(mix(mix(seed) ^ index) ^ static_cast<std::uint64_t>(stream));
}

std::uint64_t shared_scene_seed(std::uint64_t seed) { return mix(mix(seed) ^ 0x5CE11Eull); }

std::uint64_t SplitMix64::next() {
  state_ += 0x9E3779B97F4A7C15ull;
  std::uint64_t z = state_;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Eigen::Isometry3f SensorPose::transform() const {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() = orientation.normalized().toRotationMatrix();
  T.translation() = position;
  return T;
}

Eigen::Quaternionf uniform_random_rotation(SplitMix64& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t2 = 2.0 * std::numbers::pi * u2, t3 = 2.0 * std::numbers::pi * u3;
  Eigen::Quaterniond q(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3));
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q.normalized().cast<float>();
}

float bar_surface_distance_lower_bound(const BarSegment& bar, const Eigen::Vector3f& p) {
  const Eigen::Vector3f ab = bar.b - bar.a;
  const float len2 = ab.squaredNorm();
  const float t = len2 > 0 ? std::clamp((p - bar.a).dot(ab) / len2, 0.0f, 1.0f) : 0.0f;
  return (p - (bar.a + t * ab)).norm() - bar.half_width * std::numbers::sqrt2_v<float>;
}

bool sensor_position_allowed(const SceneSpec& spec, const Scene& scene, const Eigen::Vector3f& p) {
  if (!scene.terrain.z.empty() && p.z() - scene.terrain.height_at(p.x(), p.y()) < spec.sensor_min_height) return false;
  for (const auto& bar : scene.bars)
    if (bar_surface_distance_lower_bound(bar, p) < spec.sensor_clearance) return false;
  return true;
}

SensorPose sample_sensor_pose(const SceneSpec& spec, const Scene& scene, std::uint64_t seed) {
  SplitMix64 rng(seed);
  SensorPose pose;
  if (spec.placement == SensorPlacement::Fixed) {
    const Eigen::Vector3f& f = scene.fixed_sensor;
    const float lowest = scene.terrain.z.empty() ? f.z() : scene.terrain.height_at(f.x(), f.y()) + spec.sensor_min_height;
    pose.position = {f.x(), f.y(), std::max(f.z(), lowest)};
  } else {
    const Eigen::AlignedBox3f& box = scene.structure_bounds;
    if (box.isEmpty()) throw InputError("scene '" + spec.name + "': no structure to place the sensor in");
    constexpr int kTries = 100000;
    int tries = 0;
    for (; tries < kTries; ++tries) {
      const Eigen::Vector3f p(static_cast<float>(rng.uniform(box.min().x(), box.max().x())),
                              static_cast<float>(rng.uniform(box.min().y(), box.max().y())),
                              static_cast<float>(rng.uniform(box.min().z(), box.max().z())));
      if (sensor_position_allowed(spec, scene, p)) {
        pose.position = p;
        break;
      }
    }
    if (tries == kTries)
      throw InputError("scene '" + spec.name + "': no sensor position inside the structure keeps sensor_clearance " +
                       std::to_string(spec.sensor_clearance) + " m from the bars and sensor_min_height " +
                       std::to_string(spec.sensor_min_height) + " m above the terrain");
  }
  pose.orientation = uniform_random_rotation(rng);
  return pose;
}

}  // namespace trussseg
