#include "trussseg/core/coordinates.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <cstdio>
#include <string>

#include "trussseg/core/error.hpp"

namespace trussseg {

namespace {
bool out_of_range(float v) { return std::isfinite(v) && std::abs(v) > kMaxCoordinate; }
}  // namespace

// Every segmentation call checks its whole cloud, so the check runs branch-free over blocks of
// coordinates (it vectorizes: a few hundred thousand instructions fewer per OS1-128 scan than a
// test per coordinate), and looks for the first offending point only in a block that has one.
std::size_t first_out_of_range(std::span<const Eigen::Vector3f> points) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "Vector3f is three packed floats");
  constexpr std::size_t kBlock = 1024;
  const float* v = points.empty() ? nullptr : points.data()->data();
  for (std::size_t b = 0; b < points.size(); b += kBlock) {
    const std::size_t e = std::min(points.size(), b + kBlock);
    // On the bit patterns: |v| is v without its sign bit, and non-negative floats order like their
    // patterns as integers; finite and beyond the limit <=> limit < |v| < Inf (NaN lies above Inf).
    constexpr std::int32_t kLimit = std::bit_cast<std::int32_t>(kMaxCoordinate);
    constexpr std::int32_t kInf = std::bit_cast<std::int32_t>(std::numeric_limits<float>::infinity());
    std::int32_t bad = 0;
    for (std::size_t j = 3 * b; j < 3 * e; ++j) {
      const std::int32_t a = std::bit_cast<std::int32_t>(v[j]) & 0x7fffffff;
      bad |= std::int32_t(a > kLimit) & std::int32_t(a < kInf);
    }
    if (!bad) continue;
    for (std::size_t i = b; i < e; ++i)
      if (out_of_range(points[i].x()) || out_of_range(points[i].y()) || out_of_range(points[i].z())) return i;
  }
  return points.size();
}

void throw_out_of_range(std::size_t point, int axis, double value, const std::string& what) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  throw InputError((what.empty() ? "" : what + ": ") + "point " + std::to_string(point) +
                   " has a coordinate beyond +-1e6 m (" + "xyz"[axis] + " = " + text +
                   "): not a scan in metres, or a corrupt file");
}

void require_coordinates_in_range(std::span<const Eigen::Vector3f> points) {
  const std::size_t i = first_out_of_range(points);
  if (i == points.size()) return;
  int a = 0;
  while (!out_of_range(points[i][a])) ++a;
  throw_out_of_range(i, a, double(points[i][a]));
}

bool within_coordinate_range(const Eigen::Vector3f& p) {
  return (p.array().abs() <= kMaxCoordinate).all();  // false for NaN too
}

void require_position_in_range(const Eigen::Vector3f& p, const char* what) {
  if (within_coordinate_range(p)) return;
  char text[96];
  std::snprintf(text, sizeof text, "(%g, %g, %g)", double(p.x()), double(p.y()), double(p.z()));
  throw InputError(std::string(what) + " " + text + " is beyond +-1e6 m or not finite: not a position in metres");
}

}  // namespace trussseg
