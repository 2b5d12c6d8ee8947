#include "trussseg/faces/face_instances.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <deque>

#include "trussseg/core/error.hpp"
#include "trussseg/core/stagger.hpp"
#include "trussseg/core/point_cloud.hpp"

namespace trussseg {
namespace {

constexpr float kPi = 3.14159265358979f;

void validate(const FaceInstancesConfig& c) {
  if (!(c.junction_ratio > 1)) throw InputError("faces junction_ratio: must be > 1");
  if (!(c.attach_distance >= 0)) throw InputError("faces attach_distance: must be >= 0");
  if (c.attach_passes < 0 || c.attach_passes > 100) throw InputError("faces attach_passes: must be in [0, 100]");
  if (c.min_face_points < 3) throw InputError("faces min_face_points: must be >= 3");
  if (!(c.curved_normal_deg > 0)) throw InputError("faces curved_normal_deg: must be > 0");
  if (!(c.fit.footprint_share >= 0) || !(c.fit.beam_divergence_deg >= 0) || !(c.fit.beam_exit_diameter >= 0))
    throw InputError("faces footprint_share / beam_divergence_deg / beam_exit_diameter: must be >= 0");
}

/// A region's points on a grid in its plane, occupancy dilated by one cell so that the gaps
/// between scan rows and columns close, with the run length through each cell along both axes.
struct Raster {
  int nu = 0, nv = 0;
  std::vector<std::int32_t> cell;    ///< per region point
  std::vector<std::uint8_t> occ;     ///< per cell, dilated
  std::vector<std::uint16_t> ru, rv;  ///< per cell: run of occupied cells along u, along v

  Raster(std::span<const Eigen::Vector3f> points, std::span<const std::int32_t> region, const Eigen::Vector3f& origin,
         const Eigen::Vector3f& u, const Eigen::Vector3f& v, float size) {
    float lo_u = INFINITY, lo_v = INFINITY, hi_u = -INFINITY, hi_v = -INFINITY;
    for (const auto i : region) {
      const Eigen::Vector3f d = points[std::size_t(i)] - origin;
      lo_u = std::min(lo_u, u.dot(d)), hi_u = std::max(hi_u, u.dot(d));
      lo_v = std::min(lo_v, v.dot(d)), hi_v = std::max(hi_v, v.dot(d));
    }
    // At most ~64k cells whatever the region: a bigger one is rasterized coarser.
    const float cells = (hi_u - lo_u) * (hi_v - lo_v) / (size * size);
    if (cells > float(1 << 16)) size *= std::sqrt(cells / float(1 << 16));
    nu = int((hi_u - lo_u) / size) + 3;
    nv = int((hi_v - lo_v) / size) + 3;
    std::vector<std::uint8_t> raw(std::size_t(nu) * std::size_t(nv), 0);
    cell.reserve(region.size());
    for (const auto i : region) {
      const Eigen::Vector3f d = points[std::size_t(i)] - origin;
      const int a = 1 + std::clamp(int((u.dot(d) - lo_u) / size), 0, nu - 3);
      const int b = 1 + std::clamp(int((v.dot(d) - lo_v) / size), 0, nv - 3);
      cell.push_back(b * nu + a);
      raw[std::size_t(b * nu + a)] = 1;
    }
    occ.assign(raw.size(), 0);
    for (int b = 1; b < nv - 1; ++b)
      for (int a = 1; a < nu - 1; ++a)
        if (raw[std::size_t(b * nu + a)])
          for (int db = -1; db <= 1; ++db)
            for (int da = -1; da <= 1; ++da) occ[std::size_t((b + db) * nu + a + da)] = 1;
    ru.assign(occ.size(), 0);
    rv.assign(occ.size(), 0);
    for (int b = 0; b < nv; ++b) fill_runs(b * nu, 1, nu, ru);
    for (int a = 0; a < nu; ++a) fill_runs(a, nu, nv, rv);
  }

  void fill_runs(int start, int stride, int n, std::vector<std::uint16_t>& run) const {
    for (int k = 0; k < n;) {
      if (!occ[std::size_t(start + k * stride)]) {
        ++k;
        continue;
      }
      int e = k;
      while (e < n && occ[std::size_t(start + e * stride)]) ++e;
      const auto len = std::uint16_t(std::min(e - k, 65535));
      for (int m = k; m < e; ++m) run[std::size_t(start + m * stride)] = len;
      k = e;
    }
  }

  /// Per region point: the shorter of its two runs (cells), the strip's width where it lies.
  std::vector<std::uint16_t> short_runs() const {
    std::vector<std::uint16_t> s(cell.size());
    for (std::size_t p = 0; p < cell.size(); ++p) s[p] = std::min(ru[std::size_t(cell[p])], rv[std::size_t(cell[p])]);
    return s;
  }
};

/// Median distance from the region's points to their nearest neighbour: the raster's cell size.
float point_spacing(std::span<const Eigen::Vector3f> points, std::span<const std::int32_t> region,
                    const NeighbourLists& lists) {
  std::vector<float> nearest;
  nearest.reserve(region.size());
  for (const auto i : region) {
    float best = INFINITY;
    for (const auto j : lists.others(std::size_t(i))) best = std::min(best, (points[std::size_t(j)] - points[std::size_t(i)]).squaredNorm());
    if (std::isfinite(best)) nearest.push_back(best);
  }
  if (nearest.empty()) return 0.02f;
  std::nth_element(nearest.begin(), nearest.begin() + std::ptrdiff_t(nearest.size() / 2), nearest.end());
  return std::clamp(std::sqrt(nearest[nearest.size() / 2]), 0.01f, 0.10f);
}

/// Pairs of faces whose points are neighbours, each once.
std::vector<std::pair<std::int32_t, std::int32_t>> touching_faces(const NeighbourLists& lists,
                                                                  const std::vector<std::int32_t>& label) {
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
  for (std::size_t i = 0; i < label.size(); ++i) {
    if (label[i] < 0) continue;
    for (const auto j : lists.others(i)) {
      const std::int32_t g = label[std::size_t(j)];
      if (g > label[i]) pairs.emplace_back(label[i], g);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

/// Point moments of a region: enough to fit the plane of a union of regions in O(1).
struct Moments {
  double n = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  Moments& operator+=(const Moments& o) {
    n += o.n, sum += o.sum, outer += o.outer;
    return *this;
  }
  /// Unit normal and RMS distance of the least-squares plane.
  std::pair<Eigen::Vector3d, double> plane() const {
    const Eigen::Vector3d mean = sum / n;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(outer / n - mean * mean.transpose());
    return {eig.eigenvectors().col(0), std::sqrt(std::max(0.0, eig.eigenvalues()[0]))};
  }
};

/// Step 2b: touching regions in one plane joined. Region growing with a curvature stop cuts a
/// close face wherever a row of noisy normals crosses it, and a face seen at a slant has normals
/// biased towards the rays, by 10 deg and more from piece to piece; but one plane still fits the
/// pieces as closely as each of them. (So it does the faces of bars meeting at a node, which
/// step 3 takes apart again.) A box's corner fails the test: a plane through two perpendicular
/// faces misses their points by a quarter width.
std::vector<std::vector<std::int32_t>> merge_coplanar(std::span<const Eigen::Vector3f> points, Regions regions,
                                                      const NeighbourLists& lists, const FaceInstancesConfig& c) {
  std::vector<Moments> moments(regions.clusters.size());
  for (std::size_t r = 0; r < moments.size(); ++r)
    for (const auto i : regions.clusters[r]) {
      const Eigen::Vector3d p = points[std::size_t(i)].cast<double>();
      moments[r].n += 1, moments[r].sum += p, moments[r].outer.noalias() += p * p.transpose();
    }
  std::vector<std::int32_t> parent(moments.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = std::int32_t(i);
  auto root = [&](std::int32_t i) {
    while (parent[std::size_t(i)] != i) i = parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];
    return i;
  };
  const double cos_max = std::cos(c.merge_angle_deg * kPi / 180);
  for (const auto& [a, b] : touching_faces(lists, regions.label)) {
    const std::int32_t ra = root(a), rb = root(b);
    if (ra == rb) continue;
    const auto [na, ea] = moments[std::size_t(ra)].plane();
    const auto [nb, eb] = moments[std::size_t(rb)].plane();
    if (std::abs(na.dot(nb)) < cos_max) continue;
    Moments both = moments[std::size_t(ra)];
    both += moments[std::size_t(rb)];
    if (both.plane().second > c.merge_residual_ratio * std::max(ea, eb) + c.merge_distance) continue;
    parent[std::size_t(ra)] = rb;
    moments[std::size_t(rb)] = both;
  }
  std::vector<std::vector<std::int32_t>> groups(moments.size());
  for (std::size_t r = 0; r < moments.size(); ++r) {
    auto& g = groups[std::size_t(root(std::int32_t(r)))];
    g.insert(g.end(), regions.clusters[r].begin(), regions.clusters[r].end());
  }
  std::erase_if(groups, [](const auto& g) { return g.empty(); });
  return groups;
}

/// Step 3: the strips of a coplanar region, split at their junctions. Returns one point list per
/// strip (the region itself when it has no junction).
std::vector<std::vector<std::int32_t>> split_strips(std::span<const Eigen::Vector3f> points,
                                                    std::vector<std::int32_t> region, const Face& fit,
                                                    const NeighbourLists& lists, float ratio) {
  std::vector<std::vector<std::int32_t>> out;
  const float size = point_spacing(points, region, lists);
  const Eigen::Vector3f across = fit.across();
  // The strips' directions: the face's long axis, or for a compact region (a cross of equal
  // strips has no principal axis) the turn every 7.5 deg that makes the strips narrowest.
  float best_angle = 0;
  if (fit.length < 3 * fit.width) {
    double best = INFINITY;
    for (int k = 0; k < 12; ++k) {
      const float a = float(k) * kPi / 24;
      const Eigen::Vector3f u = std::cos(a) * fit.axis + std::sin(a) * across;
      const Raster r(points, region, fit.centre, u, fit.normal.cross(u), size);
      double sum = 0;
      for (const auto s : r.short_runs()) sum += s;
      if (sum < best) best = sum, best_angle = a;
    }
  }
  const Eigen::Vector3f u = std::cos(best_angle) * fit.axis + std::sin(best_angle) * across;
  const Raster r(points, region, fit.centre, u, fit.normal.cross(u), size);
  std::vector<std::uint16_t> short_run = r.short_runs();
  std::nth_element(short_run.begin(), short_run.begin() + std::ptrdiff_t(short_run.size() / 2), short_run.end());
  const float limit = ratio * float(short_run[short_run.size() / 2]);
  // Cell classes: 1 along u, 2 along v, 3 junction (0 = empty). A short blob counts as along u.
  std::vector<std::uint8_t> cls(r.occ.size(), 0);
  bool any_junction = false;
  for (std::size_t c = 0; c < cls.size(); ++c) {
    if (!r.occ[c]) continue;
    const bool long_u = float(r.ru[c]) > limit, long_v = float(r.rv[c]) > limit;
    cls[c] = long_u && long_v ? 3 : long_v ? 2 : 1;
  }
  for (const auto c : r.cell) any_junction = any_junction || cls[std::size_t(c)] == 3;
  if (!any_junction) {
    out.push_back(std::move(region));
    return out;
  }
  // Strips: 4-connected cells of one class; then junction cells flood from the strips around them.
  std::vector<std::int32_t> comp(cls.size(), -1);
  std::deque<std::int32_t> queue;
  std::int32_t comps = 0;
  const int steps[4] = {1, -1, r.nu, -r.nu};
  for (std::size_t c = 0; c < cls.size(); ++c) {
    if (cls[c] == 0 || cls[c] == 3 || comp[c] >= 0) continue;
    comp[c] = comps;
    queue.push_back(std::int32_t(c));
    while (!queue.empty()) {
      const std::int32_t x = queue.front();
      queue.pop_front();
      for (const int s : steps) {
        const std::int32_t y = x + s;
        if (y < 0 || std::size_t(y) >= cls.size() || cls[std::size_t(y)] != cls[c] || comp[std::size_t(y)] >= 0) continue;
        comp[std::size_t(y)] = comps;
        queue.push_back(y);
      }
    }
    ++comps;
  }
  for (std::size_t c = 0; c < cls.size(); ++c)
    if (comp[c] >= 0) queue.push_back(std::int32_t(c));
  while (!queue.empty()) {
    const std::int32_t x = queue.front();
    queue.pop_front();
    for (const int s : steps) {
      const std::int32_t y = x + s;
      if (y < 0 || std::size_t(y) >= cls.size() || cls[std::size_t(y)] != 3 || comp[std::size_t(y)] >= 0) continue;
      comp[std::size_t(y)] = comp[std::size_t(x)];
      queue.push_back(y);
    }
  }
  out.resize(std::size_t(std::max(comps, 1)));
  for (std::size_t p = 0; p < region.size(); ++p) out[std::size_t(std::max(comp[std::size_t(r.cell[p])], 0))].push_back(region[p]);
  std::erase_if(out, [](const auto& g) { return g.empty(); });
  return out;
}

/// Step 4: every structure point goes to the face, among its own and those of its neighbours,
/// whose plane is nearest: left-out points within attach_distance, assigned ones when another
/// plane is nearer by a noise margin. Region growing lets an edge point join the first region
/// that reaches it, often the face round the corner.
void reassign_to_nearest_plane(std::span<const Eigen::Vector3f> points, std::span<const std::int32_t> structure,
                               const NeighbourLists& lists, const std::vector<Face>& faces,
                               std::vector<std::int32_t>& label, const FaceInstancesConfig& config) {
  constexpr float kMargin = 0.003f;  // a few mm: coplanar strips tie, and a point keeps its own
  auto distance = [&](std::int32_t f, const Eigen::Vector3f& p) {
    return std::abs(faces[std::size_t(f)].normal.dot(p) + faces[std::size_t(f)].offset());
  };
  for (int pass = 0; pass < config.attach_passes; ++pass) {
    std::vector<std::pair<std::int32_t, std::int32_t>> moves;
    for (const auto s : structure) {
      const auto i = std::size_t(s);
      const std::int32_t own = label[i];
      float best = own >= 0 ? distance(own, points[i]) - kMargin : config.attach_distance;
      std::int32_t to = -1;
      for (const auto j : lists.others(i)) {
        const std::int32_t f = label[std::size_t(j)];
        if (f < 0 || f == own || f == to) continue;
        const float d = distance(f, points[i]);
        if (d <= best) best = d, to = f;
      }
      if (to >= 0) moves.emplace_back(std::int32_t(i), to);
    }
    if (moves.empty()) break;
    for (const auto& [i, f] : moves) label[std::size_t(i)] = f;
  }
}

/// Mean angle (deg) between the points' normals and `n`.
float normal_spread_deg(const Normals& normals, std::span<const std::int32_t> members, const Eigen::Vector3f& n) {
  double sum = 0;
  std::size_t count = 0;
  for (const auto i : members) {
    const Eigen::Vector3f& m = normals.normal[std::size_t(i)];
    if (!m.allFinite()) continue;
    sum += std::acos(std::min(1.0f, std::abs(m.dot(n))));
    ++count;
  }
  return count ? float(sum / double(count)) * 180 / kPi : 0.0f;
}

}  // namespace

FaceInstances segment_faces(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask, int width,
                            int height, const FaceInstancesConfig& config) {
  validate(config);
  if (!mask.empty() && mask.size() != points.size())
    throw InputError("faces: mask has " + std::to_string(mask.size()) + " entries for " +
                     std::to_string(points.size()) + " points");
  if (!config.pixel_shift_by_row.empty()) {
    if (width < 0 || height < 0 || std::size_t(width) * std::size_t(height) != points.size())
      throw InputError("pixel_shift_by_row: the cloud is not organized: only an organized scan has rows to destagger");
    const std::vector<std::size_t> order = destagger_order(std::uint32_t(width), std::uint32_t(height), config.pixel_shift_by_row);
    FaceInstancesConfig destaggered = config;
    destaggered.pixel_shift_by_row.clear();
    FaceInstances r = segment_faces(permuted(points, order), mask.empty() ? std::vector<std::uint8_t>{} : permuted(mask, order),
                                    width, height, destaggered);
    r.face = unpermuted(r.face, order);
    r.bar = unpermuted(r.bar, order);
    return r;
  }
  const Eigen::Vector3f eye = config.normals.viewpoint;
  // Step 0: steps 1-4 see the smoothed points, the final fit the measured ones (smoothing moves
  // points along their rays, which at a slant narrows a face).
  const std::span<const Eigen::Vector3f> measured = points;
  std::vector<Eigen::Vector3f> smoothed;
  if (config.smoothing.window > 0 && is_organized_layout(points.size(), width, height)) {
    std::vector<std::uint8_t> excluded(points.size(), 0);
    if (!mask.empty())
      for (std::size_t i = 0; i < points.size(); ++i) excluded[i] = !mask[i];
    smoothed = smooth_ranges(points, width, height, excluded, config.smoothing);
    points = smoothed;
  }
  // Steps 1-2.
  const NeighbourLists lists = normal_neighbourhoods(points, mask, config.normals, width, height);
  const Normals normals = normals_from_neighbourhoods(points, lists, eye);
  std::vector<std::vector<std::int32_t>> merged =
      merge_coplanar(points, grow_regions(normals, lists, config.growing), lists, config);

  // Step 3: regions fitted and split into strips.
  std::vector<std::vector<std::int32_t>> groups;
  for (auto& region : merged) {
    const Face fit = fit_face(points, region, eye, config.fit, true);
    if (!config.split_junctions || region.size() < 30) {
      groups.push_back(std::move(region));
      continue;
    }
    for (auto& g : split_strips(points, std::move(region), fit, lists, config.junction_ratio)) groups.push_back(std::move(g));
  }
  FaceInstances out;
  out.face.assign(points.size(), -1);
  for (auto& g : groups) {
    if (g.size() < std::size_t(config.min_face_points)) continue;
    for (const auto i : g) out.face[std::size_t(i)] = std::int32_t(out.faces.size());
    out.faces.push_back(fit_face(points, g, eye, config.fit, true));
  }

  // Steps 4-5: points to their nearest plane, faces refitted on all their points.
  std::vector<std::int32_t> structure;
  for (std::size_t i = 0; i < points.size(); ++i)
    if ((mask.empty() || mask[i]) && is_valid(points[i])) structure.push_back(std::int32_t(i));
  reassign_to_nearest_plane(points, structure, lists, out.faces, out.face, config);
  std::vector<std::vector<std::int32_t>> members(out.faces.size());
  for (const auto i : structure)
    if (out.face[std::size_t(i)] >= 0) members[std::size_t(out.face[std::size_t(i)])].push_back(i);
  for (std::size_t f = 0; f < members.size(); ++f) {
    out.faces[f] = fit_face(config.fit_smoothed ? points : measured, members[f], eye, config.fit);
    out.faces[f].shape = normal_spread_deg(normals, members[f], out.faces[f].normal) > config.curved_normal_deg
                             ? FaceShape::Curved
                             : FaceShape::Planar;
  }
  out.bars = group_faces_into_bars(out.faces, touching_faces(lists, out.face), config.bars);
  out.bar.assign(points.size(), -1);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (out.face[i] >= 0) out.bar[i] = out.faces[std::size_t(out.face[i])].bar;
  return out;
}

}  // namespace trussseg
