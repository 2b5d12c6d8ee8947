#include "trussseg/faces/bar_grouping.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace trussseg {
namespace {

std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t i) {
  while (parent[std::size_t(i)] != i) i = parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];
  return i;
}

bool same_bar(const Face& a, const Face& b, const BarGroupingConfig& c) {
  constexpr float kDeg = 3.14159265f / 180.0f;
  if (std::abs(a.axis.dot(b.axis)) < std::cos(c.max_axis_angle_deg * kDeg)) return false;
  if (std::abs(a.normal.dot(b.normal)) > std::cos(c.min_normal_angle_deg * kDeg)) return false;
  const Eigen::Vector3f d = b.centre - a.centre;
  const float across = (d - a.axis * a.axis.dot(d)).norm();
  return across <= c.max_centre_offset * std::max(a.width, b.width);
}

}  // namespace

std::vector<BarInstance> group_faces_into_bars(std::span<Face> faces,
                                               std::span<const std::pair<std::int32_t, std::int32_t>> adjacent,
                                               const BarGroupingConfig& config) {
  std::vector<std::int32_t> parent(faces.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& [i, j] : adjacent) {
    if (i < 0 || j < 0 || std::size_t(i) >= faces.size() || std::size_t(j) >= faces.size() || i == j) continue;
    if (same_bar(faces[std::size_t(i)], faces[std::size_t(j)], config))
      parent[std::size_t(find_root(parent, i))] = find_root(parent, j);
  }
  std::vector<BarInstance> bars;
  std::vector<std::int32_t> bar_of_root(faces.size(), -1);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const std::int32_t r = find_root(parent, std::int32_t(f));
    if (bar_of_root[std::size_t(r)] < 0) {
      bar_of_root[std::size_t(r)] = std::int32_t(bars.size());
      bars.emplace_back();
    }
    faces[f].bar = bar_of_root[std::size_t(r)];
    bars[std::size_t(faces[f].bar)].faces.push_back(std::int32_t(f));
  }
  for (auto& bar : bars) {
    const Face* largest = &faces[std::size_t(bar.faces[0])];
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (const auto f : bar.faces) {
      const Face& face = faces[std::size_t(f)];
      sum += face.centre * float(face.points);
      bar.points += face.points;
      if (face.points > largest->points) largest = &face;
    }
    bar.axis = largest->axis;
    bar.centre = sum / float(std::max<std::uint32_t>(bar.points, 1));
    float lo = INFINITY, hi = -INFINITY;
    for (const auto f : bar.faces) {
      const Face& face = faces[std::size_t(f)];
      const float s = bar.axis.dot(face.centre - bar.centre);
      const float half = 0.5f * face.length * std::abs(bar.axis.dot(face.axis));
      lo = std::min(lo, s - half);
      hi = std::max(hi, s + half);
    }
    bar.length = hi - lo;
  }
  return bars;
}

}  // namespace trussseg
