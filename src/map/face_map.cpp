#include "trussseg/map/face_map.hpp"

#include <algorithm>
#include <cmath>

#include "trussseg/core/error.hpp"

namespace trussseg {
namespace {

constexpr float kDeg = 3.14159265358979f / 180.0f;

std::uint64_t cell_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t kMask = 0x1FFFFF;
  return std::uint64_t(x & kMask) | std::uint64_t(y & kMask) << 21 | std::uint64_t(z & kMask) << 42;
}

/// The grid cells a face's axis segment passes through, sampled at half a cell; with `reach` 1,
/// their neighbours as well (a query: a face on a cell boundary is indexed on either side of it).
template <typename F>
void for_each_cell(const MapFace& f, float cell, int reach, F&& visit) {
  const int steps = std::max(1, int(std::ceil(f.length / (0.5f * cell))));
  std::vector<std::uint64_t> done;
  for (int k = 0; k <= steps; ++k) {
    const Eigen::Vector3f p = f.centre + (-0.5f * f.length + f.length * float(k) / float(steps)) * f.axis;
    const auto x = std::int64_t(std::floor(p.x() / cell)), y = std::int64_t(std::floor(p.y() / cell)),
               z = std::int64_t(std::floor(p.z() / cell));
    for (int dx = -reach; dx <= reach; ++dx)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dz = -reach; dz <= reach; ++dz) {
          const std::uint64_t key = cell_key(x + dx, y + dy, z + dz);
          if (std::find(done.begin(), done.end(), key) != done.end()) continue;
          done.push_back(key);
          visit(key);
        }
  }
}

/// Interval of `f` along `axis`, relative to `origin`.
std::pair<float, float> extent_on(const MapFace& f, const Eigen::Vector3f& origin, const Eigen::Vector3f& axis) {
  const float c = axis.dot(f.centre - origin);
  const float half = 0.5f * f.length * std::abs(axis.dot(f.axis));
  return {c - half, c + half};
}

}  // namespace

FaceMap::FaceMap(const FaceMapConfig& config) : config_(config) {
  if (!(config.cell > 0.01f)) throw InputError("map cell: must be > 0.01 m");
  if (!(config.max_plane_distance >= 0) || !(config.max_across_offset >= 0))
    throw InputError("map max_plane_distance / max_across_offset: must be >= 0");
}

std::int32_t FaceMap::join_bars(std::int32_t a, std::int32_t b) {
  auto root = [&](std::int32_t i) {
    while (bar_parent_[std::size_t(i)] != i) i = bar_parent_[std::size_t(i)] = bar_parent_[std::size_t(bar_parent_[std::size_t(i)])];
    return i;
  };
  a = root(a), b = root(b);
  if (a != b) bar_parent_[std::size_t(std::max(a, b))] = std::min(a, b);
  return std::min(a, b);
}

std::int32_t FaceMap::find_match(const MapFace& f, std::int32_t self) const {
  const float cos_max = std::cos(config_.max_normal_angle_deg * kDeg);
  std::int32_t best = -1;
  float best_distance = INFINITY;
  std::vector<std::int32_t> seen;
  for_each_cell(f, config_.cell, 1, [&](std::uint64_t key) {
    const auto it = grid_.find(key);
    if (it == grid_.end()) return;
    for (const auto id : it->second) {
      if (id == self || std::find(seen.begin(), seen.end(), id) != seen.end()) continue;
      seen.push_back(id);
      const MapFace& m = faces_[std::size_t(id)];
      if (m.views == 0) continue;
      if (m.normal.dot(f.normal) < cos_max) continue;
      const Eigen::Vector3f d = f.centre - m.centre;
      const float plane = std::abs(m.normal.dot(d));
      if (plane > config_.max_plane_distance) continue;
      if (std::abs(m.normal.cross(m.axis).dot(d)) > config_.max_across_offset * std::max(m.width, f.width)) continue;
      const auto [a0, a1] = extent_on(m, m.centre, m.axis);
      const auto [b0, b1] = extent_on(f, m.centre, m.axis);
      if (std::min(a1, b1) - std::max(a0, b0) < std::min(config_.min_overlap, 0.5f * std::min(m.length, f.length)))
        continue;
      if (plane < best_distance) best_distance = plane, best = id;
    }
  });
  return best;
}

void FaceMap::index(std::int32_t id) {
  for_each_cell(faces_[std::size_t(id)], config_.cell, 0, [&](std::uint64_t key) {
    auto& ids = grid_[key];
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
  });
}

void FaceMap::merge(std::int32_t id, const MapFace& f) {
  MapFace& m = faces_[std::size_t(id)];
  const double wm = double(m.points), wf = double(f.points), w = wm + wf;
  // Extents along the point-weighted axis, united; the plane and width point-weighted.
  const float sign = m.axis.dot(f.axis) >= 0 ? 1.0f : -1.0f;
  const Eigen::Vector3f axis = (m.axis + sign * float(wf / w) * f.axis).normalized();
  const auto [a0, a1] = extent_on(m, m.centre, axis);
  const auto [b0, b1] = extent_on(f, m.centre, axis);
  const float lo = std::min(a0, b0), hi = std::max(a1, b1);
  const Eigen::Vector3f mean = (m.centre * float(wm) + f.centre * float(wf)) / float(w);
  m.normal = (m.normal * float(wm) + f.normal * float(wf)).normalized();
  m.axis = (axis - m.normal * m.normal.dot(axis)).normalized();
  // The centre: the weighted mean across the axis, the united extent's middle along it.
  const Eigen::Vector3f mid = m.centre + axis * (0.5f * (lo + hi));
  m.centre = mean - m.axis * m.axis.dot(mean - mid);
  m.length = hi - lo;
  m.width = float((m.width * wm + f.width * wf) / w);
  m.residual = float(std::sqrt((m.residual * m.residual * wm + f.residual * f.residual * wf) / w));
  // Two map faces of one surface merging may share views: at most one view per scan so far.
  m.views = std::min<std::uint32_t>(m.views + f.views, std::uint32_t(scans_ + 1));
  m.points += f.points;
  if (f.bar >= 0) m.bar = m.bar >= 0 ? join_bars(m.bar, f.bar) : f.bar;
  if (wf > wm) m.shape = f.shape;  // the better-seen view decides
  index(id);
}

void FaceMap::add_scan(std::span<const Face> faces, const Eigen::Isometry3f& sensor_to_world) {
  if (!sensor_to_world.matrix().allFinite()) throw InputError("map: a scan's pose is not finite");
  const Eigen::Matrix3f R = sensor_to_world.linear();
  // Scan bar b becomes bar id first_bar + b, joined with the bars of the map faces it merges into.
  const auto first_bar = std::int32_t(bar_parent_.size());
  std::int32_t scan_bars = 0;
  for (const Face& f : faces) scan_bars = std::max(scan_bars, f.bar + 1);
  for (std::int32_t b = 0; b < scan_bars; ++b) bar_parent_.push_back(first_bar + b);
  bool died = false;
  for (const Face& face : faces) {
    if (face.points < config_.min_points || !face.centre.allFinite() || face.length <= 0) continue;
    MapFace f;
    f.centre = sensor_to_world * face.centre;
    f.normal = (R * face.normal).normalized();
    f.axis = (R * face.axis).normalized();
    f.width = face.width, f.length = face.length, f.residual = face.residual;
    f.views = 1, f.points = face.points, f.shape = face.shape;
    f.bar = face.bar >= 0 ? first_bar + face.bar : -1;
    const std::int32_t id = find_match(f, -1);
    if (id < 0) {
      if (f.bar < 0) {
        f.bar = std::int32_t(bar_parent_.size());
        bar_parent_.push_back(f.bar);
      }
      faces_.push_back(f);
      index(std::int32_t(faces_.size() - 1));
      continue;
    }
    merge(id, f);
    // The grown face may now overlap other map faces of the same surface (two partial views
    // that a third one joins): they merge into it.
    for (std::int32_t other; (other = find_match(faces_[std::size_t(id)], id)) >= 0;) {
      const MapFace absorbed = faces_[std::size_t(other)];
      merge(id, absorbed);
      faces_[std::size_t(other)].views = 0;  // dead: dropped below
      died = true;
    }
    index(id);
  }
  if (died) {
    std::erase_if(faces_, [](const MapFace& m) { return m.views == 0; });
    grid_.clear();
    for (std::size_t i = 0; i < faces_.size(); ++i) index(std::int32_t(i));
  }
  // Bar ids renumbered 0.. from their roots, so faces() reads final ids and the union-find holds
  // one entry per bar of the map, not per bar of every scan.
  std::unordered_map<std::int32_t, std::int32_t> renumber;
  for (auto& m : faces_)
    if (m.bar >= 0) m.bar = renumber.emplace(join_bars(m.bar, m.bar), std::int32_t(renumber.size())).first->second;
  bar_parent_.resize(renumber.size());
  for (std::size_t b = 0; b < bar_parent_.size(); ++b) bar_parent_[b] = std::int32_t(b);
  ++scans_;
}

void FaceMap::assign(std::vector<MapFace> faces) {
  faces_ = std::move(faces);
  grid_.clear();
  bar_parent_.clear();
  std::int32_t bars = 0;
  for (const auto& f : faces_) bars = std::max(bars, f.bar + 1);
  for (std::int32_t b = 0; b < bars; ++b) bar_parent_.push_back(b);
  for (std::size_t i = 0; i < faces_.size(); ++i) index(std::int32_t(i));
}

std::vector<MapBar> FaceMap::bars() const {
  std::vector<MapBar> out;
  std::unordered_map<std::int32_t, std::size_t> slot;
  for (std::size_t i = 0; i < faces_.size(); ++i) {
    if (faces_[i].bar < 0) continue;
    const auto [it, fresh] = slot.emplace(faces_[i].bar, out.size());
    if (fresh) out.push_back({faces_[i].bar, {}});
    out[it->second].faces.push_back(std::int32_t(i));
  }
  return out;
}

std::size_t FaceMap::memory_bytes() const {
  std::size_t bytes = faces_.capacity() * sizeof(MapFace) + bar_parent_.capacity() * sizeof(std::int32_t);
  for (const auto& [key, ids] : grid_) bytes += sizeof(key) + sizeof(ids) + ids.capacity() * sizeof(std::int32_t);
  return bytes;
}

}  // namespace trussseg
