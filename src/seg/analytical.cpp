#include "trussseg/seg/analytical.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "trussseg/core/error.hpp"
#include "trussseg/core/coordinates.hpp"
#include "trussseg/seg/density_filter.hpp"
#include "trussseg/seg/mixed_pixels.hpp"
#include "trussseg/seg/normals.hpp"
#include "trussseg/seg/range_smoothing.hpp"
#include "trussseg/seg/ransac_plane.hpp"
#include "trussseg/seg/region_growing.hpp"
#include "trussseg/seg/voxel_grid.hpp"

namespace trussseg {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point& t) {
  const auto now = Clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - t).count();
  t = now;
  return ms;
}

enum class RegionKind : std::uint8_t { Other, BarFace, Support };

/// Improved mode: what a region's shape says it is. Widths are those of a uniform strip with the
/// region's variances (full width = 2·sqrt(3 λ)).
RegionKind classify_region(const ClusterReport& r, const AnalyticalConfig& c, const Eigen::Vector4f* plane) {
  const float mid_width = 2.0f * std::sqrt(3.0f * r.eigenvalues[1]);
  const float thickness = std::sqrt(r.eigenvalues[0]);
  if (thickness > c.planarity_max) return RegionKind::Other;
  if (plane && std::abs(r.normal.dot(plane->head<3>())) > c.parallel_min_cos &&
      std::abs(plane_distance(*plane, r.centroid)) < c.coplanar_tolerance)
    return RegionKind::Support;
  if (mid_width >= c.support_min_width) return RegionKind::Support;
  if (mid_width <= c.bar_max_width) return RegionKind::BarFace;
  return RegionKind::Other;
}

/// The cells (sorted, unique keys) of a grid of `cell` in the region's own plane that its points
/// occupy, and the number of cells of their bounding rectangle.
struct OccupiedCells {
  std::vector<std::int64_t> keys;
  double box = 1;
  static std::int64_t key(std::int64_t iu, std::int64_t iv) { return (iu << 32) ^ std::int64_t(std::uint32_t(iv)); }
};

OccupiedCells occupied_cells(std::span<const Eigen::Vector3f> points, std::span<const std::int32_t> members,
                             const ClusterReport& r, float cell) {
  const Eigen::Vector3f e1 = r.main_axis, e2 = r.normal.cross(r.main_axis).normalized();
  OccupiedCells out;
  std::vector<std::int64_t>& keys = out.keys;
  keys.reserve(members.size());
  float u0 = std::numeric_limits<float>::infinity(), u1 = -u0, v0 = u0, v1 = -u0;
  for (std::int32_t m : members) {
    const Eigen::Vector3f d = points[std::size_t(m)] - r.centroid;
    const float u = d.dot(e1), v = d.dot(e2);
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    // Through int64: a float -> uint32 conversion of a negative cell index is undefined (clang's
    // UBSan reports it; GCC's does not check float conversions). Clamped, NaN to 0, as cell_index().
    auto index = [cell](float x) {
      const float f = std::floor(x / cell);
      return f > -1e15f && f < 1e15f ? std::int64_t(f) : f > 0 ? std::int64_t(1e15) : f < 0 ? -std::int64_t(1e15) : 0;
    };
    keys.push_back(OccupiedCells::key(index(u), index(v)));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  out.box = std::max(1.0, double(std::floor(u1 / cell) - std::floor(u0 / cell) + 1) *
                              double(std::floor(v1 / cell) - std::floor(v0 / cell) + 1));
  return out;
}

/// Fraction of the region's bounding rectangle (in its own plane) covered by its points, on a grid
/// of `cell` (fill_cell, 0.3 m). A support surface is filled; the coplanar outer faces of a
/// lattice, which region growing joins at the nodes into one broad region, cover a small fraction
/// (bars 0.15 m wide every 2 m fill about a quarter of the cells).
float fill_ratio(const OccupiedCells& cells) { return float(double(cells.keys.size()) / cells.box); }

/// Fraction of the occupied cells whose eight neighbours are all occupied. A plate, however much of
/// its bounding rectangle is lost to the shadows of the bars in front of it or to the view, is
/// mostly interior; the coplanar faces of a lattice are strips of bars at most a cell or two wide
/// (bar_max_width is 1.5 fill cells), interior at the nodes at most.
float interior_fraction(const OccupiedCells& cells) {
  if (cells.keys.empty()) return 0;
  std::size_t interior = 0;
  for (const std::int64_t k : cells.keys) {
    const std::int64_t iu = k >> 32, iv = std::int64_t(std::int32_t(std::uint32_t(k & 0xffffffff)));
    bool all = true;
    for (int du = -1; du <= 1 && all; ++du)
      for (int dv = -1; dv <= 1 && all; ++dv)
        if ((du || dv) && !std::binary_search(cells.keys.begin(), cells.keys.end(), OccupiedCells::key(iu + du, iv + dv)))
          all = false;
    interior += all;
  }
  return float(double(interior) / double(cells.keys.size()));
}

/// Union-find with path halving.
struct DisjointSets {
  std::vector<std::int32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) {
    for (std::size_t i = 0; i < n; ++i) parent[i] = std::int32_t(i);
  }
  std::int32_t find(std::int32_t x) {
    while (parent[std::size_t(x)] != x) x = parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
    return x;
  }
  void unite(std::int32_t a, std::int32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
  }
};

/// Improved mode: connected groups of structure points (through the neighbour lists) in which
/// regions that cannot be bar faces (planar but wider than a bar, or not planar) cover more surface
/// than the bar faces are clutter, not structure. A tree is an octagonal trunk, whose faces look like bar faces,
/// under a canopy of broad facets or scattered returns; the lattice is bar faces nearly throughout.
void reject_clutter_components(AnalyticalResult& res, std::span<const Eigen::Vector3f> points, const Eigen::Vector3f& sensor,
                               const NeighbourLists& lists, const std::vector<RegionKind>& kinds) {
  const std::size_t n = res.pred.size();
  DisjointSets sets(n);
  // A bar-face region is connected through the same neighbour lists and all its points are
  // structure: join them to its first point up front, so that the edges inside such a region
  // (most edges) need no find below.
  auto bar_region = [&](std::size_t i) {
    const std::int32_t g = res.region[i];
    return g >= 0 && kinds[std::size_t(g)] == RegionKind::BarFace ? g : -1;
  };
  std::vector<std::int32_t> region_root(kinds.size(), -1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t g = bar_region(i);
    if (!res.pred[i] || g < 0) continue;
    std::int32_t& root = region_root[std::size_t(g)];
    if (root < 0) root = std::int32_t(i);
    else sets.parent[i] = root;  // root < i and root is its own parent: a valid union
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!res.pred[i]) continue;
    const std::int32_t gi = bar_region(i);
    // Neighbours mostly share i's component already: find i's root once per point, not per edge.
    // (i's own entry would join i with itself.)
    std::int32_t ri = sets.find(std::int32_t(i));
    for (std::int32_t j : lists.others(i)) {
      if (!res.pred[std::size_t(j)] || (gi >= 0 && res.region[std::size_t(j)] == gi)) continue;
      const std::int32_t rj = sets.find(j);
      if (rj == ri) continue;
      const std::int32_t lo = std::min(ri, rj);
      sets.parent[std::size_t(std::max(ri, rj))] = lo;
      ri = lo;
    }
  }
  // Every parent has a lower index than its child (unions link the larger root under the smaller,
  // path halving only shortcuts), so one pass in index order leaves each point pointing at its
  // root: its parent was flattened before it.
  for (std::size_t i = 0; i < n; ++i) sets.parent[i] = sets.parent[std::size_t(sets.parent[i])];
  // Compared by area, not by points: a return stands for a patch of surface that grows with the
  // squared range, and a lattice around the sensor shows its nearest nodes (balls, plates: not bar
  // faces) in more returns than all its bars further out.
  std::vector<float> bar(n, 0), other(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!res.pred[i] || res.region[i] < 0) continue;
    const RegionKind k = kinds[std::size_t(res.region[i])];
    const auto root = std::size_t(sets.parent[i]);
    const float area = (points[i] - sensor).squaredNorm();
    if (k == RegionKind::BarFace) bar[root] += area;
    else if (k == RegionKind::Other) other[root] += area;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!res.pred[i]) continue;
    const auto root = std::size_t(sets.parent[i]);
    if (other[root] > bar[root]) res.pred[i] = 0;
  }
}

/// The coarse step's rule: within the RANSAC threshold of the support plane, if one was found.
bool in_ground_slab(const AnalyticalResult& res, float threshold, const Eigen::Vector3f& p) {
  return res.plane_found && std::abs(plane_distance(res.plane, p)) <= threshold;
}

/// Per point: 1 if it has a finite position and is not `excluded` (the mixed-pixel filter's
/// verdicts; empty: none). NaN points (no return) and excluded ones take part in no stage and end
/// as background.
std::vector<std::uint8_t> finite_mask(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> excluded) {
  std::vector<std::uint8_t> valid(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) valid[i] = points[i].allFinite() && (excluded.empty() || !excluded[i]);
  return valid;
}

/// Coarse step (paper §5.1): the support plane by RANSAC on voxel centroids (a voxel grid makes
/// the ground's weight independent of the scan's range-dependent density); every valid point in
/// the slab is coarse ground, every other one structure.
void coarse_step(const AnalyticalConfig& c, std::span<const Eigen::Vector3f> points,
                 const std::vector<std::uint8_t>& valid, AnalyticalResult& res, Clock::time_point& t) {
  const std::vector<Eigen::Vector3f> voxels = voxel_grid_centroids(points, c.voxel_leaf, valid);
  res.timings.voxel_ms = ms_since(t);
  PlaneFit fit = fit_plane_ransac(voxels, c.ransac);
  if (fit.found && c.plane_to_densest_layer)
    fit = refine_plane_to_densest_layer(voxels, fit.plane, c.ransac.distance_threshold);
  res.timings.ransac_ms = ms_since(t);
  res.plane = fit.plane;
  res.plane_found = fit.found;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!valid[i]) continue;
    if (in_ground_slab(res, c.ransac.distance_threshold, points[i]))
      res.coarse_ground[i] = 1;
    else
      res.pred[i] = 1;
  }
  res.timings.coarse_ms = ms_since(t);
}

/// What the fine step's stages share: the lists region growing (and the vote, the clutter filter
/// and the density filter) walk, and each point's normal and, in the improved mode, the shape of
/// its neighbourhood.
struct FineNeighbourhoods {
  NeighbourLists lists;               ///< within the domain
  Normals normals;                    ///< NaN outside the domain
  std::vector<float> spread;          ///< improved: λ1/λ2 of the neighbourhood
  std::vector<Eigen::Vector3f> axis;  ///< improved: its main axis
};

/// Normals and region-growing neighbourhoods over `domain`. The paper authors' code takes normals
/// over the whole cloud and region-growing neighbours (another k) within the domain; by default
/// one set of lists serves both, which halves the neighbour searches. The lists come from
/// `points`, the covariances from `normal_points` (the same, or their range-smoothed copy).
FineNeighbourhoods fine_neighbourhoods(const AnalyticalConfig& c, std::span<const Eigen::Vector3f> points,
                                       std::span<const Eigen::Vector3f> normal_points,
                                       const std::vector<std::uint8_t>& valid, const std::vector<std::uint8_t>& domain,
                                       int width, int height) {
  const NormalsConfig& nc = c.normals;
  const bool own_rg_lists = c.normals_whole_cloud || (c.rg_k > 0 && c.rg_k != nc.k);
  const std::vector<std::uint8_t>& normals_domain = c.normals_whole_cloud ? valid : domain;
  FineNeighbourhoods f;
  f.lists = normal_neighbourhoods(points, normals_domain, nc, width, height);
  f.normals = normals_from_neighbourhoods(normal_points, f.lists, nc.viewpoint, c.shape_classifier ? &f.spread : nullptr,
                                          c.shape_classifier ? &f.axis : nullptr);
  if (own_rg_lists) {
    NormalsConfig rc = nc;
    rc.k = c.rg_k > 0 ? c.rg_k : nc.k;
    f.lists = normal_neighbourhoods(points, domain, rc, width, height);
    // Only domain points grow or join regions.
    const Eigen::Vector3f none = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    for (std::size_t i = 0; i < points.size(); ++i)
      if (!domain[i]) f.normals.normal[i] = none;
  }
  return f;
}

/// Improved mode: a line-like neighbourhood (linear_max) has no normal, so it joins no region. If
/// the line rises out of the support plane (line_min_rise) it is a bar seen one pixel wide, voted
/// structure; lying in the plane it is a far scan ring of the ground, which keeps the coarse
/// decision. Returns the votes (-1 undecided, 1 structure) the regions' votes start from.
std::vector<std::int8_t> take_out_lines(const AnalyticalConfig& c, const AnalyticalResult& res, FineNeighbourhoods& f) {
  const std::size_t n = f.normals.normal.size();
  std::vector<std::int8_t> vote(n, -1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    if (f.spread[i] >= c.linear_max || !std::isfinite(f.spread[i])) continue;
    f.normals.normal[i] = Eigen::Vector3f::Constant(nan);
    if (res.plane_found && std::abs(f.axis[i].dot(res.plane.head<3>())) > c.line_min_rise) vote[i] = 1;
  }
  return vote;
}

/// The paper's region test: every region the eigen check accepts joins the structure.
void accept_checked_regions(const AnalyticalConfig& c, std::span<const Eigen::Vector3f> points, const Regions& regions,
                            AnalyticalResult& res) {
  for (const auto& members : regions.clusters) {
    res.clusters.push_back(check_cluster(points, members, c.cluster_check));
    if (res.clusters.back().accepted)
      for (std::int32_t m : members) res.pred[std::size_t(m)] = 1;
  }
}

/// Improved mode: each region's kind by its shape (classify_region), and its points' votes: bar
/// faces 1, support 0, other regions leave them undecided.
std::vector<RegionKind> classify_regions(const AnalyticalConfig& c, std::span<const Eigen::Vector3f> points,
                                         const Regions& regions, AnalyticalResult& res, std::vector<std::int8_t>& vote) {
  std::vector<RegionKind> kinds;
  kinds.reserve(regions.clusters.size());
  for (const auto& members : regions.clusters) {
    ClusterReport r = check_cluster(points, members, c.cluster_check);
    RegionKind kind = classify_region(r, c, res.plane_found ? &res.plane : nullptr);
    // Broad and planar but sparse: the coplanar faces of a lattice, i.e. bar faces. Not for
    // regions lying like the ground near the support plane: far ground is sparse because the
    // scan rings spread apart, not because it has holes.
    const bool ground_like =
        res.plane_found && std::abs(r.normal.dot(res.plane.head<3>())) > c.parallel_min_cos &&
        std::abs(plane_distance(res.plane, r.centroid)) < c.ground_like_slab_factor * c.ransac.distance_threshold;
    if (kind == RegionKind::Support && !ground_like && c.support_min_fill > 0) {
      const OccupiedCells cells = occupied_cells(points, members, r, c.fill_cell);
      if (fill_ratio(cells) < c.support_min_fill &&
          !(c.support_min_interior > 0 && interior_fraction(cells) >= c.support_min_interior))
        kind = RegionKind::BarFace;
    }
    r.accepted = kind == RegionKind::BarFace;
    r.support = kind == RegionKind::Support;
    res.clusters.push_back(r);
    kinds.push_back(kind);
    if (kind == RegionKind::Other) continue;
    for (std::int32_t m : members) vote[std::size_t(m)] = kind == RegionKind::BarFace ? 1 : 0;
  }
  return kinds;
}

/// Improved mode: points in no decisive region take the majority of their decided neighbours,
/// else keep the coarse decision. Rounds are synchronous (a round sees only the previous round's
/// votes), so the result does not depend on the visiting order; only the points still undecided
/// are visited, a few percent of the scan after the first round.
void propagate_votes(const AnalyticalConfig& c, std::span<const Eigen::Vector3f> points,
                     const std::vector<std::uint8_t>& valid, const FineNeighbourhoods& f, const AnalyticalResult& res,
                     std::vector<std::int8_t>& vote) {
  // Next to a bar's foot a ground point's neighbourhood straddles ground and bar, so it joins no
  // region and the vote would call it structure: close to the support plane it is background.
  if (c.ground_snap > 0 && res.plane_found)
    for (std::size_t i = 0; i < points.size(); ++i)
      if (valid[i] && res.region[i] < 0 && std::abs(plane_distance(res.plane, points[i])) <= c.ground_snap) vote[i] = 0;
  std::vector<std::int32_t> pending;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (valid[i] && vote[i] < 0) pending.push_back(std::int32_t(i));
  std::vector<std::pair<std::int32_t, std::int8_t>> decided;
  for (int round = 0; round < c.vote_rounds && !pending.empty(); ++round) {
    decided.clear();
    std::size_t still = 0;
    for (const std::int32_t pi : pending) {
      const auto i = std::size_t(pi);
      int yes = 0, no = 0;
      for (std::int32_t j : f.lists.others(i)) {  // i itself is undecided: no vote
        if (vote[std::size_t(j)] == 1) ++yes;
        else if (vote[std::size_t(j)] == 0) ++no;
      }
      if (yes + no == 0) {
        pending[still++] = pi;
        continue;
      }
      // Next to a bar face and not lying like the support (normal off the plane normal, or
      // clearly above it): the edge of a bar, whose neighbourhood straddles two faces and so
      // joined neither; otherwise the majority decides.
      const Eigen::Vector3f& ni = f.normals.normal[i];
      const bool ground_like = res.plane_found && ni.allFinite() &&
                               std::abs(ni.dot(res.plane.head<3>())) > c.vote_parallel_min_cos &&
                               std::abs(plane_distance(res.plane, points[i])) < c.vote_ground_factor * c.coplanar_tolerance;
      decided.emplace_back(pi, (yes > no || (yes > 0 && !ground_like)) ? 1 : 0);
    }
    pending.resize(still);
    for (const auto& [i, v] : decided) vote[std::size_t(i)] = v;
  }
}

/// The whole pipeline on every point (row_step aside): coarse step, fine step (normals, region
/// growing, then the paper's region test or the improved mode's shape classes and votes), density
/// filter. Each stage's time goes to res.timings. Points with excluded[i] != 0 (empty: none) are
/// treated as no-return rays by every stage, as NaN points are. `normal_points` (empty: `points`)
/// are the positions the normals are computed from, index for index.
AnalyticalResult segment_all_rows(const AnalyticalConfig& c, std::span<const Eigen::Vector3f> points,
                                  std::span<const Eigen::Vector3f> normal_points,
                                  std::span<const std::uint8_t> excluded, int width, int height) {
  const auto t_start = Clock::now();
  auto t = t_start;
  AnalyticalResult res;
  const std::size_t n = points.size();
  res.pred.assign(n, 0);
  res.coarse_ground.assign(n, 0);
  res.region.assign(n, -1);
  if (!is_organized_layout(n, width, height)) width = height = 0;
  const std::vector<std::uint8_t> valid = finite_mask(points, excluded);

  if (c.coarse) coarse_step(c, points, valid, res, t);

  NeighbourLists lists;          // the fine step's, kept for the density filter; empty without it
  bool lists_cover_all = false;  // over every valid point: the density filter can reuse them
  if (c.fine) {
    // The paper runs the fine step on the coarse ground only; without the coarse step, and in the
    // improved mode (whose regions may overrule the slab anywhere), on every point.
    const std::vector<std::uint8_t>& domain = (c.coarse && !c.shape_classifier) ? res.coarse_ground : valid;
    // Normals and shapes live only in this block, so the density filter's peak memory is not raised.
    FineNeighbourhoods fine =
        fine_neighbourhoods(c, points, normal_points.empty() ? points : normal_points, valid, domain, width, height);
    lists_cover_all = &domain == &valid;
    std::vector<std::int8_t> vote;  // improved: -1 undecided, 0 background, 1 structure
    if (c.shape_classifier) vote = take_out_lines(c, res, fine);
    res.timings.normals_ms = ms_since(t);
    Regions regions = grow_regions(fine.normals, fine.lists, c.region_growing);
    res.timings.region_growing_ms = ms_since(t);

    res.clusters.reserve(regions.clusters.size());
    res.region = std::move(regions.label);  // the stages below read the clusters' member lists only
    if (!c.shape_classifier) {
      accept_checked_regions(c, points, regions, res);
    } else {
      const std::vector<RegionKind> kinds = classify_regions(c, points, regions, res, vote);
      propagate_votes(c, points, valid, fine, res, vote);
      for (std::size_t i = 0; i < n; ++i)
        if (valid[i] && vote[i] >= 0) res.pred[i] = std::uint8_t(vote[i]);
      if (c.component_filter) reject_clutter_components(res, points, c.normals.viewpoint, fine.lists, kinds);
    }
    lists = std::move(fine.lists);
    res.timings.clusters_ms = ms_since(t);
  }

  if (c.density) {
    density_filter(points, res.pred, c.density_filter, lists_cover_all ? &lists : nullptr,
                   excluded.empty() ? std::span<const std::uint8_t>{} : std::span<const std::uint8_t>(valid));
    res.timings.density_ms = ms_since(t);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!valid[i]) res.pred[i] = 0;
  res.timings.total_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_start).count();
  return res;
}

/// row_step > 1: the pipeline on rows 0, step, 2 step, ... of the range image, then every other
/// pixel takes the decision (and region) of the nearest segmented pixel among the rows above and
/// below it in its column and the two beside it, if that one lies within normals_max_distance: a
/// neighbour the fine step could have used. With none that near (far ground, whose rings spread
/// apart; an edge with background behind) it keeps the coarse decision, as points in no region
/// do. Coarse ground is decided for every point by the plane itself. Cluster reports describe the
/// segmented rows. Excluded points (as in segment_all_rows) are no-return rays in the copied rows
/// and get no decision of their own.
AnalyticalResult segment_every_nth_row(const AnalyticalConfig& c, std::span<const Eigen::Vector3f> points,
                                       std::span<const Eigen::Vector3f> normal_points,
                                       std::span<const std::uint8_t> excluded, int width, int height) {
  const auto t_start = Clock::now();
  const int step = c.row_step;
  const int sub_height = (height + step - 1) / step;
  const std::size_t w = std::size_t(width);
  std::vector<Eigen::Vector3f> sub(std::size_t(sub_height) * w);
  for (int r = 0; r < sub_height; ++r)
    std::copy_n(points.begin() + std::ptrdiff_t(std::size_t(r) * step * w), w, sub.begin() + std::ptrdiff_t(std::size_t(r) * w));
  // The rows are a copy anyway: excluded pixels become NaN in it, so the sub-image needs no mask.
  if (!excluded.empty())
    for (std::size_t r = 0; r < std::size_t(sub_height); ++r)
      for (std::size_t col = 0; col < w; ++col)
        if (excluded[r * std::size_t(step) * w + col]) sub[r * w + col] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  // The same rows of the normals' positions (NaN where the copy is).
  std::vector<Eigen::Vector3f> sub_normal;
  if (!normal_points.empty()) {
    sub_normal.resize(sub.size());
    for (std::size_t s = 0; s < sub.size(); ++s)
      sub_normal[s] = sub[s].allFinite() ? normal_points[(s / w) * std::size_t(step) * w + s % w] : sub[s];
  }
  const double copy_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_start).count();
  AnalyticalResult part = segment_all_rows(c, sub, sub_normal, {}, width, sub_height);

  const auto t_rows = Clock::now();
  AnalyticalResult res;
  const std::size_t n = points.size();
  res.pred.assign(n, 0);
  res.coarse_ground.assign(n, 0);
  res.region.assign(n, -1);
  res.plane = part.plane;
  res.plane_found = part.plane_found;
  res.clusters = std::move(part.clusters);
  res.timings = part.timings;
  const float max_d2 = c.normals.max_distance * c.normals.max_distance;
  for (int r = 0; r < height; ++r) {
    const int above = r / step, below = above + 1;  // segmented rows (in `sub`) around row r
    for (int col = 0; col < width; ++col) {
      const std::size_t i = std::size_t(r) * w + std::size_t(col);
      const Eigen::Vector3f& p = points[i];
      if (!p.allFinite() || (!excluded.empty() && excluded[i])) continue;
      res.coarse_ground[i] = in_ground_slab(res, c.ransac.distance_threshold, p);  // no plane without the coarse step
      if (r % step == 0) {
        const std::size_t s = std::size_t(above) * w + std::size_t(col);
        res.pred[i] = part.pred[s];
        res.region[i] = part.region[s];
        continue;
      }
      std::size_t best = 0;
      float best_d2 = max_d2;
      bool found = false;
      auto consider = [&](std::size_t s) {
        const float d2 = (sub[s] - p).squaredNorm();  // NaN for no return: fails the test
        if (d2 <= best_d2 && (!found || d2 < best_d2)) best = s, best_d2 = d2, found = true;
      };
      const bool has_below = below < sub_height;
      if (col > 0 && col + 1 < width) {
        // Away from the wrap (all but two columns): the six candidates at fixed offsets.
        const std::size_t a = std::size_t(above) * w + std::size_t(col), b = a + w;
        consider(a), consider(a - 1), consider(a + 1);
        if (has_below) consider(b), consider(b - 1), consider(b + 1);
      } else {
        for (int sr : {above, below}) {
          if (sr >= sub_height) continue;
          for (int dc : {0, -1, 1}) {
            // The column beside, wrapping around the 360 deg image.
            int cc = col + dc;
            cc = cc < 0 ? cc + width : cc >= width ? cc - width : cc;
            consider(std::size_t(sr) * w + std::size_t(cc));
          }
        }
      }
      if (!found) {
        res.pred[i] = res.plane_found && !res.coarse_ground[i];
        continue;
      }
      res.pred[i] = part.pred[best];
      res.region[i] = part.region[best];
    }
  }
  res.timings.rows_ms = copy_ms + std::chrono::duration<double, std::milli>(Clock::now() - t_rows).count();
  res.timings.total_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_start).count();
  return res;
}

}  // namespace

AnalyticalSegmenter::AnalyticalSegmenter(AnalyticalConfig config) : config_(std::move(config)) { validate(config_); }

AnalyticalResult AnalyticalSegmenter::segment(std::span<const Eigen::Vector3f> points, std::uint32_t width,
                                              std::uint32_t height) const {
  constexpr std::size_t kMaxPoints = std::size_t(std::numeric_limits<std::int32_t>::max());
  if (points.size() > kMaxPoints)
    throw InputError("analytical: " + std::to_string(points.size()) + " points, more than the 2^31 - 1 it can index");
  // No returns sent as (0, 0, 0) become NaN, the one convention of every stage; a copy only for a
  // cloud that has some (core/no_return.hpp).
  std::vector<Eigen::Vector3f> marked;
  if (count_no_returns(points, config_.no_return) > 0) {
    marked.assign(points.begin(), points.end());
    mark_no_returns(marked, config_.no_return);
    points = marked;
  }
  require_coordinates_in_range(points);
  // An organized layout has width * height = size <= 2^31 - 1 and height >= 2, so both fit an int
  // (and the padded range image too); any other layout is unorganized.
  const bool organized = width > 0 && height > 1 && std::size_t(width) * height == points.size();
  const int w = organized ? int(width) : 0, h = organized ? int(height) : 0;
  // Mixed pixels become no-return points for every stage (so background), found on the full image
  // before row_step picks rows: a mixed pixel's neighbours are those of the full image. They are
  // taken out through the stages' validity mask (finite_mask), so the cloud is not copied.
  std::vector<std::uint8_t> mixed;
  if (config_.mixed_pixel_filter && organized) mixed = find_mixed_pixels(points, w, h, config_.mixed_pixels);
  // Smoothed ranges serve the normals' covariances only (range_smoothing.hpp); neighbourhoods,
  // the support plane, region shapes and distances stay on the measured points, so a smoothed
  // corner cannot move a region's extent or a point's slab. Mixed pixels neither move nor pull
  // their neighbours.
  std::vector<Eigen::Vector3f> smoothed;
  const bool rows = config_.row_step > 1 && organized && h >= 2 * config_.row_step;
  if (config_.range_smoothing.window > 0 && organized)
    smoothed = smooth_ranges(points, w, h, mixed, config_.range_smoothing, rows ? config_.row_step : 1);
  if (rows) return segment_every_nth_row(config_, points, smoothed, mixed, w, h);
  return segment_all_rows(config_, points, smoothed, mixed, w, h);
}

}  // namespace trussseg
