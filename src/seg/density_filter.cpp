#include "trussseg/seg/density_filter.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "spatial_hash.hpp"
#include "trussseg/seg/neighbourhood.hpp"
#include "trussseg/core/error.hpp"

namespace trussseg {
namespace {

/// Points of the selection bucketed by cell (counting sort on dense cell ids), and within a cell
/// by octant (the eight half-size sub-cells): points of one octant are all within the radius of
/// each other (its diagonal is 0.87 r), so a point scanning its own cell outwards from its own
/// slot meets its octant's points first.
struct Buckets {
  detail::CellMap map{16};
  std::vector<std::int32_t> start;  // per cell id, into order; size cells + 1
  std::vector<std::int32_t> order;  // point indices grouped by cell
  std::vector<Eigen::Vector3f> pts; // positions in `order` order (cache-friendly scans)
  std::vector<std::int32_t> cell_of_slot;  // cell id of each slot
};

Buckets bucket(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> sel, float inv_cell) {
  Buckets b;
  b.map = detail::CellMap(points.size() / 8 + 16);
  std::vector<std::int32_t> cell(points.size(), -1);
  std::vector<std::int32_t> counts;  // per (cell, octant)
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!sel[i] || !points[i].allFinite()) continue;
    const Eigen::Vector3i c = detail::cell_of(points[i], inv_cell);
    const std::int32_t id = b.map.insert(detail::cell_key(c.x(), c.y(), c.z()));
    if (std::size_t(id) * 8 == counts.size()) counts.resize(counts.size() + 8, 0);
    const Eigen::Vector3i h = detail::cell_of(points[i], 2.0f * inv_cell);
    const int octant = (h.x() & 1) | ((h.y() & 1) << 1) | ((h.z() & 1) << 2);
    cell[i] = id * 8 + octant;
    ++counts[std::size_t(cell[i])];
  }
  std::vector<std::int32_t> fill(counts.size() + 1, 0);
  for (std::size_t c = 0; c < counts.size(); ++c) fill[c + 1] = fill[c] + counts[c];
  b.start.resize(counts.size() / 8 + 1);
  for (std::size_t c = 0; c < b.start.size(); ++c) b.start[c] = fill[c * 8];
  b.order.resize(std::size_t(fill.back()));
  b.pts.resize(b.order.size());
  b.cell_of_slot.resize(b.order.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (cell[i] >= 0) {
      const auto slot = std::size_t(fill[std::size_t(cell[i])]++);
      b.order[slot] = std::int32_t(i);
      b.pts[slot] = points[i];
      b.cell_of_slot[slot] = cell[i] / 8;
    }
  return b;
}

void check(const DensityFilterConfig& c) {
  // Bounded so that the hash grid's cells stay meaningful (a 1e-30 m radius put every point of a
  // scan into one clamped cell) and a count's work stays bounded by its cap.
  if (!(c.radius >= 1e-3f && c.radius <= 1e3f)) throw InputError("density_radius: must be in [0.001, 1000] m");
  if (c.min_neighbours < 0 || c.min_neighbours > 10000) throw InputError("density_min_neighbours: must be in [0, 10000]");
  if (!(c.reference_range >= 0) || !std::isfinite(c.reference_range))
    throw InputError("density_reference_range: must be >= 0 (0 = fixed threshold)");
  if (c.min_floor < 0) throw InputError("density_min_floor: must be >= 0");
}

}  // namespace

int required_neighbours(const DensityFilterConfig& c, float rho) {
  if (c.reference_range <= 0 || !(rho > c.reference_range)) return c.min_neighbours;
  const float s = c.reference_range / rho;
  const int need = int(std::ceil(float(c.min_neighbours) * s * s));
  return std::min(c.min_neighbours, std::max(c.min_floor, need));
}

std::vector<int> count_neighbours(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> selected,
                                  float radius, int cap, std::span<const std::uint8_t> query) {
  if (selected.size() != points.size()) throw InputError("density filter: mask size differs from the cloud");
  if (!(radius > 0) || !std::isfinite(radius)) throw InputError("density_radius: must be a positive number of metres");
  if (!query.empty() && query.size() != points.size()) throw InputError("density filter: query mask size differs");
  std::vector<int> out(points.size(), 0);
  const Buckets b = bucket(points, selected, 1.0f / radius);
  const float r2 = radius * radius;
  // Every count is exact up to cap (distances are tested one by one) and stops as soon as it
  // passes cap, so the work per point is bounded by the points it has to look at before it finds
  // cap + 1 within the radius. The own cell comes first, outwards from the point's own slot (its
  // octant, all within the radius, lies around it): duplicates and clouds squeezed into one cell
  // then cost O(cap) per point instead of a scan of the whole cell (O(n^2) for n copies of one
  // point). A point left unsettled by its cell has fewer than cap + 1 octant mates, so at most
  // 8 (cap + 1) points per cell scan the neighbouring cells: linear in all.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, b.order.size(), 4096), [&](const auto& range) {
    for (std::size_t s = range.begin(); s < range.end(); ++s) {
      if (!query.empty() && !query[std::size_t(b.order[s])]) continue;
      const Eigen::Vector3f p = b.pts[s];
      const std::int32_t own = b.cell_of_slot[s];
      int n = 0;  // n includes the point itself, hence cap + 1.
      {
        const std::ptrdiff_t lo = b.start[std::size_t(own)], hi = b.start[std::size_t(own) + 1];
        const std::ptrdiff_t at = std::ptrdiff_t(s);
        for (std::ptrdiff_t d = 0; n <= cap && (at - d >= lo || at + d < hi); ++d) {
          if (at + d < hi) n += (b.pts[std::size_t(at + d)] - p).squaredNorm() <= r2;
          if (d > 0 && at - d >= lo && n <= cap) n += (b.pts[std::size_t(at - d)] - p).squaredNorm() <= r2;
        }
      }
      const Eigen::Vector3i c = detail::cell_of(p, 1.0f / radius);
      for (int dz = -1; dz <= 1 && n <= cap; ++dz)
        for (int dy = -1; dy <= 1 && n <= cap; ++dy)
          for (int dx = -1; dx <= 1 && n <= cap; ++dx) {
            if (dx == 0 && dy == 0 && dz == 0) continue;
            const std::int32_t id = b.map.find(detail::cell_key(c.x() + dx, c.y() + dy, c.z() + dz));
            if (id < 0 || id == own) continue;  // own: far clamped or wrapped cells may share a key
            for (std::int32_t t = b.start[std::size_t(id)]; t < b.start[std::size_t(id) + 1] && n <= cap; ++t)
              n += (b.pts[std::size_t(t)] - p).squaredNorm() <= r2;
          }
      out[std::size_t(b.order[s])] = std::min(cap, n - 1);
    }
  });
  return out;
}

void density_filter(std::span<const Eigen::Vector3f> points, std::vector<std::uint8_t>& keep,
                    const DensityFilterConfig& config, const NeighbourLists* hint,
                    std::span<const std::uint8_t> present) {
  check(config);
  if (keep.size() != points.size()) throw InputError("density filter: mask size differs from the cloud");
  if (hint && hint->count.size() != points.size()) throw InputError("density filter: hint lists do not match the cloud");
  if (!present.empty() && present.size() != points.size())
    throw InputError("density filter: presence mask size differs from the cloud");
  auto exists = [&](std::size_t i) { return points[i].allFinite() && (present.empty() || present[i]); };
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!exists(i)) keep[i] = 0;
  if (config.min_neighbours == 0) return;
  const float r2 = config.radius * config.radius;
  // The points that count as neighbours: the kept ones, or every finite (present) point
  // (count_all). `keep` itself changes only after every count is taken.
  std::vector<std::uint8_t> finite;
  if (config.count_all) {
    finite.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) finite[i] = exists(i);
  }
  const std::vector<std::uint8_t>& counted = config.count_all ? finite : keep;
  std::vector<int> need(points.size(), 0);
  std::vector<std::uint8_t> unsure(points.size(), 0);
  bool any_unsure = false;
  // A fixed threshold (the paper's, and the improved preset's) needs no range per point.
  const bool fixed = config.reference_range <= 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!keep[i]) continue;
    need[i] = fixed ? config.min_neighbours : required_neighbours(config, (points[i] - config.sensor).norm());
    if (hint) {
      // Any listed neighbour within the radius is a true neighbour: enough of them settles it,
      // so the search stops there (the improved preset needs one).
      int found = 0;
      for (std::int32_t j : hint->others(i)) {
        found += std::size_t(j) != i && counted[std::size_t(j)] && (points[std::size_t(j)] - points[i]).squaredNorm() <= r2;
        if (found >= need[i]) break;
      }
      if (found >= need[i]) continue;
    }
    unsure[i] = 1;
    any_unsure = true;
  }
  if (!any_unsure) return;
  // Few points left to count (the improved preset: its lists settle nearly all): the grid is built
  // only over the counted points of the cells those points search (their own and the 26 around),
  // which are then exactly the cells' contents a full grid would give, so every count is the same.
  std::vector<std::uint8_t> near;
  std::size_t n_unsure = 0, n_counted = 0;
  for (std::size_t i = 0; i < points.size(); ++i) n_unsure += unsure[i], n_counted += counted[i] != 0;
  if (n_unsure * 64 < n_counted) {
    const float inv = 1.0f / config.radius;
    detail::CellMap searched(n_unsure * 27 + 16);
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!unsure[i]) continue;
      const Eigen::Vector3i c = detail::cell_of(points[i], inv);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) searched.insert(detail::cell_key(c.x() + dx, c.y() + dy, c.z() + dz));
    }
    near.assign(points.size(), 0);
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!counted[i] || !points[i].allFinite()) continue;
      const Eigen::Vector3i c = detail::cell_of(points[i], inv);
      near[i] = searched.find(detail::cell_key(c.x(), c.y(), c.z())) >= 0;
    }
  }
  const std::vector<int> n =
      count_neighbours(points, near.empty() ? counted : near, config.radius, config.min_neighbours, unsure);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (unsure[i] && n[i] < need[i]) keep[i] = 0;
}

}  // namespace trussseg
