#include "trussseg/sim/random_bars.hpp"

#include <algorithm>
#include <cmath>

#include "trussseg/core/error.hpp"

namespace trussseg {

float point_segment_distance(const Eigen::Vector3f& q, const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const Eigen::Vector3f ab = b - a;
  const float len2 = ab.squaredNorm();
  const float t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0f, 1.0f) : 0.0f;
  return (a + t * ab - q).norm();
}

void validate_random_bars_params(const RandomBarsParams& p, const std::string& what) {
  const auto range = [&](float lo, float hi, float min_allowed, const char* field) {
    if (!std::isfinite(lo) || !std::isfinite(hi) || lo < min_allowed || hi < lo)
      throw InputError(what + ": random_bars." + field + " must be [min, max] with " +
                       std::to_string(min_allowed).substr(0, 4) + " <= min <= max");
  };
  if (p.count_min < 1 || p.count_max < p.count_min || p.count_max > 10000)
    throw InputError(what + ": random_bars.count must be [min, max] with 1 <= min <= max <= 10000");
  range(p.length_min, p.length_max, 0.01f, "length");
  range(p.width_min, p.width_max, 0.001f, "width");
  range(p.distance_min, p.distance_max, 0.0f, "distance");
  if (p.width_max > 0.5f * p.length_min)
    throw InputError(what + ": random_bars.width max must be at most half the smallest length");
  if (!std::isfinite(p.max_elevation) || p.max_elevation < 0)
    throw InputError(what + ": random_bars.max_elevation must be >= 0");
  if (!std::isfinite(p.flat_pad) || p.flat_pad < 0 || p.flat_pad > 1000)
    throw InputError(what + ": random_bars.flat_pad must be in [0, 1000] m");
  if (p.profile != BarProfile::Box)
    throw InputError(what + ": random_bars.profile must be box (the paper's parallelepipeds)");
}

std::vector<Bar> add_random_bars(TriangleMesh& mesh, const RandomBarsParams& p, const Heightfield& ground,
                                 const Eigen::Vector3f& sensor, float clearance, std::uint32_t first_label,
                                 Rng& rng) {
  constexpr double kTau = 6.283185307179586;
  std::vector<Bar> bars;
  const int count = rng.uniform_int(p.count_min, p.count_max);
  std::uint32_t label = first_label;
  for (int n = 0; n < count; ++n) {
    const float length = float(rng.uniform(p.length_min, p.length_max));
    const float width = float(rng.uniform(p.width_min, p.width_max));
    const int kind = rng.uniform_int(0, 2);  // 0 standing, 1 lying, 2 leaning
    // A bar's section reaches half its diagonal from the axis.
    const float keep = clearance + 0.7072f * width + 0.05f;
    for (int attempt = 0; attempt < 30; ++attempt) {
      const double ang = rng.uniform(0, kTau);
      const double r = std::sqrt(rng.uniform(double(p.distance_min) * p.distance_min,
                                             double(p.distance_max) * p.distance_max));
      const float x = sensor.x() + float(r * std::cos(ang)), y = sensor.y() + float(r * std::sin(ang));
      const double azimuth = rng.uniform(0, kTau);
      const Eigen::Vector3f horizontal(float(std::cos(azimuth)), float(std::sin(azimuth)), 0);
      Eigen::Vector3f a, b;
      bool resting = false;  // a lying bar on the ground, not floating
      if (kind == 0) {
        a = {x, y, ground.height_at(x, y) - 0.05f};  // foot slightly sunk: no gap on a slope
        b = a + Eigen::Vector3f(0, 0, length);
      } else if (kind == 1) {
        const Eigen::Vector3f c(x, y, 0);
        a = c - 0.5f * length * horizontal;
        b = c + 0.5f * length * horizontal;
        // Rest on the highest of the ground under both ends and the middle, or float above it.
        float zg = std::max({ground.height_at(a.x(), a.y()), ground.height_at(b.x(), b.y()),
                             ground.height_at(x, y)});
        zg += 0.5f * width + (p.ground_contact ? 0.0f : 0.05f);  // roughness margin
        if (rng.uniform() < 0.5) zg += float(rng.uniform(0, p.max_elevation));
        else resting = true;
        a.z() = b.z() = zg;
      } else {
        const double tilt = rng.uniform(15.0, 75.0) * M_PI / 180.0;  // from the vertical
        a = {x, y, ground.height_at(x, y) - 0.05f};
        b = a + length * (float(std::cos(tilt)) * Eigen::Vector3f::UnitZ() + float(std::sin(tilt)) * horizontal);
      }
      float spin = float(rng.uniform(0, kTau));  // rotation of the section about the axis
      if (p.ground_contact && kind == 1) {  // lying
        // Spin 0 puts a face down (the side vector below is horizontal for a horizontal bar); a
        // spun square section reaches (|cos| + |sin|) half-widths below its axis, so a floating
        // bar's elevation is counted from where it would touch, and it never dips into the ground.
        if (resting && rng.uniform() < 0.5) spin = 0;
        const float drop = 0.5f * width * (std::abs(std::cos(spin)) + std::abs(std::sin(spin)));
        a.z() = b.z() = a.z() - 0.5f * width + drop;
      }
      if (point_segment_distance(sensor, a, b) < keep) continue;
      Bar bar;
      bar.a = a;
      bar.b = b;
      const Eigen::Vector3f d = (b - a).normalized();
      const Eigen::Vector3f u0 = bar_side(a, b, Eigen::Vector3f::UnitZ().cross(d).norm() > 1e-3f
                                                    ? Eigen::Vector3f(Eigen::Vector3f::UnitZ().cross(d))
                                                    : Eigen::Vector3f(Eigen::Vector3f::UnitX()));
      bar.side = (std::cos(spin) * u0 + std::sin(spin) * d.cross(u0)).normalized();
      bar.section.profile = p.profile;
      bar.section.width = width;
      bar.first_label = label;
      label = append_bar_mesh(mesh, bar, p.labels);
      bars.push_back(bar);
      break;
    }
  }
  return bars;
}

}  // namespace trussseg
