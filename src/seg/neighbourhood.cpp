#include "trussseg/seg/neighbourhood.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <nanoflann.hpp>
#include <unordered_map>

#include "offset_distances.hpp"
#include "padded_ranges.hpp"
#include "window_nearest.hpp"
#include "trussseg/core/error.hpp"

namespace trussseg {
namespace {

bool selected(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask, std::size_t i) {
  return points[i].allFinite() && (mask.empty() || mask[i] != 0);
}

void check_k(int k) {
  if (k < 1 || k > 1024) throw InputError("neighbourhood: k must be in [1, 1024], got " + std::to_string(k));
}

struct CloudAdaptor {
  const std::vector<Eigen::Vector3f>* pts;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*pts)[i][int(dim)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor,
                                                 3, std::uint32_t>;

/// Median angle between the rays of vertically and of horizontally adjacent pixels, (row,
/// column), each divided by their mean (only the ratio matters); (1, 1) where too few pairs are
/// found. Ray directions do not depend on the surfaces hit, so this is the sensor's own pitch.
/// Measured on the padded image (row stride pw, w padding pixels) at a sparse grid of pixels.
Eigen::Vector2f pixel_pitch(const std::vector<float>& xs, const std::vector<float>& ys, const std::vector<float>& zs,
                            int pw, int w, int width, int height) {
  std::vector<float> along[2];
  const int step_r = std::max(1, height / 16), step_c = std::max(1, width / 64);
  auto ray = [&](std::size_t q) { return Eigen::Vector3f(xs[q], ys[q], zs[q]).normalized(); };
  for (int r = 0; r + 1 < height; r += step_r)
    for (int c = 0; c + 1 < width; c += step_c) {
      const std::size_t q = std::size_t(r + w) * pw + (c + w);
      const Eigen::Vector3f u = ray(q);
      for (int dir = 0; dir < 2; ++dir) {
        const float chord = (ray(dir == 0 ? q + std::size_t(pw) : q + 1) - u).norm();  // ~ the angle
        if (std::isfinite(chord) && chord > 0) along[dir].push_back(chord);
      }
    }
  if (along[0].size() < 32 || along[1].size() < 32) return {1.0f, 1.0f};
  float med[2];
  for (int dir = 0; dir < 2; ++dir) {
    auto mid = along[dir].begin() + std::ptrdiff_t(along[dir].size() / 2);
    std::nth_element(along[dir].begin(), mid, along[dir].end());
    med[dir] = *mid;
  }
  const float mean = 0.5f * (med[0] + med[1]);
  return {med[0] / mean, med[1] / mean};
}

/// One row of the window search: candidate s's squared distance for column c is dist[s][c]
/// (NaN where there is no point), its cloud index ids[c + offs[s]].
struct WindowRow {
  const float* const* dist;
  const float* xs;            // the centres' x (NaN: not selected)
  const std::int32_t* ids;
  const std::ptrdiff_t* offs;
  std::size_t candidates;
  int width;
  std::size_t first;          // cloud index of column 0
};

/// Writes point i's list: itself, then the candidates of `keep` (bit s: candidate s) in spiral order.
void write_list(const WindowRow& row, int c, std::uint64_t keep, NeighbourLists& out) {
  const std::size_t i = row.first + std::size_t(c);
  std::int32_t* idx = out.index.data() + i * std::size_t(out.k);
  int n = 0;
  idx[n++] = std::int32_t(i);  // the point itself, always first
  for (; keep != 0; keep &= keep - 1) idx[n++] = row.ids[c + row.offs[std::countr_zero(keep)]];
  out.count[i] = std::uint16_t(n);
}

/// Each selected pixel's k - 1 nearest candidates within the radius, ties to the earlier in
/// spiral order, in spiral order: a group of pixels at a time in vector lanes
/// (window_nearest.hpp), for at most 64 candidates.
void nearest_of_row(const WindowRow& row, int k, float max_d2, NeighbourLists& out) {
  constexpr int kL = detail::kNearestLanes;
  std::uint64_t mask[kL];
  std::uint32_t marked[kL];
  float threshold[kL];
  for (int c0 = 0; c0 < row.width; c0 += kL) {
    detail::nearest_candidates(row.dist, std::size_t(c0), int(row.candidates), k - 1, max_d2, mask, marked, threshold);
    for (int l = 0; l < kL && c0 + l < row.width; ++l) {
      const int c = c0 + l;
      if (std::isnan(row.xs[c])) continue;  // not selected
      std::uint64_t m = mask[l];
      // More than k - 1 where several lie at the threshold: the latest of those go.
      for (int s = int(row.candidates) - 1, n = int(marked[l]); s >= 0 && n > k - 1; --s)
        if ((m >> s & 1) && row.dist[s][c] == threshold[l]) m &= ~(std::uint64_t(1) << s), --n;
      write_list(row, c, m, out);
    }
  }
}

/// nearest_of_row for any number of candidates and any k: the list is filled in spiral order,
/// then a later candidate replaces the current worst one when it is strictly nearer (each kept
/// point's key is (distance bits, spiral rank): non-negative floats order like their bit
/// patterns, and among equal distances the latest is the worst, as a stable sort would leave
/// it). Written in spiral order, as the vector version writes them.
void nearest_of_row_scalar(const WindowRow& row, int k, float max_d2, NeighbourLists& out) {
  std::vector<std::uint64_t> key(static_cast<std::size_t>(k));
  std::vector<std::uint32_t> rank(static_cast<std::size_t>(k));
  auto key_of = [](float d, std::size_t s) { return std::uint64_t(std::bit_cast<std::uint32_t>(d)) << 32 | s; };
  for (int c = 0; c < row.width; ++c) {
    if (std::isnan(row.xs[c])) continue;  // not selected
    int n = 1, worst = 1;
    float worst_d = 0;
    auto find_worst = [&] {
      worst = int(std::max_element(key.begin() + 1, key.begin() + n) - key.begin());
      worst_d = std::bit_cast<float>(std::uint32_t(key[std::size_t(worst)] >> 32));
    };
    for (std::size_t s = 0; s < row.candidates; ++s) {
      const float d = row.dist[s][c];
      if (n < k) {
        if (!(d <= max_d2)) continue;  // NaN fails too
        key[std::size_t(n++)] = key_of(d, s);
        if (n == k) find_worst();
      } else if (d < worst_d) {  // later in spiral order: nearer exactly when its distance is
        key[std::size_t(worst)] = key_of(d, s);
        find_worst();
      }
    }
    for (int j = 1; j < n; ++j) rank[std::size_t(j)] = std::uint32_t(key[std::size_t(j)]);
    std::sort(rank.begin() + 1, rank.begin() + n);
    const std::size_t i = row.first + std::size_t(c);
    std::int32_t* idx = out.index.data() + i * std::size_t(k);
    idx[0] = std::int32_t(i);  // the point itself, always first
    for (int j = 1; j < n; ++j) idx[j] = row.ids[c + row.offs[rank[std::size_t(j)]]];
    out.count[i] = std::uint16_t(n);
  }
}

}  // namespace

// Exact duplicates are collapsed before the tree is built: nanoflann visits every leaf whose box
// is not farther than the current k-th distance, and among identical points that distance is 0
// with every box at 0, so n copies of one point made each query O(n) and the cloud O(n^2) (a scan
// that stores its no-return rays as (0, 0, 0), say). The tree holds each distinct position once
// and a query expands the groups of the nearest positions in order; with no duplicates every
// group has one point and the tree, and so every answer, is the one built from the points.
struct KdTree::Impl {
  std::vector<Eigen::Vector3f> pts;    // distinct selected positions, in order of first occurrence
  std::vector<std::int32_t> start;     // group g is members[start[g] .. start[g + 1])
  std::vector<std::int32_t> members;   // cloud indices, grouped by position, ascending within a group
  CloudAdaptor adaptor{&pts};
  std::unique_ptr<Tree> tree;
};

namespace {

struct PositionHash {
  std::size_t operator()(const Eigen::Vector3f& p) const {
    std::uint32_t b[3];
    std::memcpy(b, p.data(), sizeof b);
    std::uint64_t h = (std::uint64_t(b[0]) * 0x9e3779b97f4a7c15ull) ^ (std::uint64_t(b[1]) * 0xc2b2ae3d27d4eb4full) ^
                      (std::uint64_t(b[2]) * 0x165667b19e3779f9ull);
    return std::size_t(h ^ (h >> 29));
  }
};
struct PositionEqual {  // bitwise, so that -0 and +0 stay apart (at most 8 variants of a position)
  bool operator()(const Eigen::Vector3f& a, const Eigen::Vector3f& b) const {
    return std::memcmp(a.data(), b.data(), 3 * sizeof(float)) == 0;
  }
};

}  // namespace

KdTree::KdTree(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask)
    : impl_(std::make_unique<Impl>()) {
  if (!mask.empty() && mask.size() != points.size())
    throw InputError("neighbourhood: mask size differs from the point count");
  if (points.size() > std::size_t(std::numeric_limits<std::int32_t>::max()))
    throw InputError("neighbourhood: too many points");
  std::unordered_map<Eigen::Vector3f, std::int32_t, PositionHash, PositionEqual> group_of;
  group_of.reserve(points.size());
  std::vector<std::int32_t> group(points.size(), -1), counts;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!selected(points, mask, i)) continue;
    const auto [it, added] = group_of.try_emplace(points[i], std::int32_t(impl_->pts.size()));
    if (added) {
      impl_->pts.push_back(points[i]);
      counts.push_back(0);
    }
    group[i] = it->second;
    ++counts[std::size_t(it->second)];
  }
  impl_->start.assign(counts.size() + 1, 0);
  for (std::size_t g = 0; g < counts.size(); ++g) impl_->start[g + 1] = impl_->start[g] + counts[g];
  impl_->members.resize(std::size_t(impl_->start.back()));
  std::vector<std::int32_t> fill(impl_->start.begin(), impl_->start.end() - 1);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (group[i] >= 0) impl_->members[std::size_t(fill[std::size_t(group[i])]++)] = std::int32_t(i);
  impl_->adaptor.pts = &impl_->pts;
  impl_->tree = std::make_unique<Tree>(3, impl_->adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
}

KdTree::~KdTree() = default;

std::size_t KdTree::size() const { return impl_->members.size(); }

std::size_t KdTree::knn(const Eigen::Vector3f& query, int k, std::int32_t* out_index, float* out_dist2) const {
  if (impl_->pts.empty() || k <= 0) return 0;
  // k distinct positions always hold k points (each group has at least one).
  thread_local std::vector<std::uint32_t> tmp;
  thread_local std::vector<float> tmp_d2;
  tmp.resize(std::size_t(k));
  tmp_d2.resize(std::size_t(k));
  const std::size_t found = impl_->tree->knnSearch(query.data(), std::size_t(k), tmp.data(), tmp_d2.data());
  std::size_t n = 0;
  for (std::size_t j = 0; j < found && n < std::size_t(k); ++j) {
    const std::size_t g = tmp[j];
    for (std::int32_t m = impl_->start[g]; m < impl_->start[g + 1] && n < std::size_t(k); ++m, ++n) {
      out_index[n] = impl_->members[std::size_t(m)];
      out_dist2[n] = tmp_d2[j];
    }
  }
  return n;
}

void KdTree::radius(const Eigen::Vector3f& query, float radius, std::vector<std::int32_t>& out) const {
  out.clear();
  if (impl_->pts.empty()) return;
  std::vector<std::pair<std::uint32_t, float>> matches;
  impl_->tree->radiusSearch(query.data(), radius * radius, matches, nanoflann::SearchParams(32, 0.0f, false));
  for (auto& m : matches)
    for (std::int32_t t = impl_->start[m.first]; t < impl_->start[m.first + 1]; ++t)
      out.push_back(impl_->members[std::size_t(t)]);
}

NeighbourLists knn_range_image(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask,
                               int width, int height, int k, const RangeImageWindow& window) {
  check_k(k);
  // Pixels are indexed with int32 ids, as the k-d tree's points are.
  if (points.size() > std::size_t(std::numeric_limits<std::int32_t>::max()))
    throw InputError("neighbourhood: too many points");
  if (!is_organized_layout(points.size(), width, height))
    throw InputError("neighbourhood: width x height does not match the point count");
  if (!mask.empty() && mask.size() != points.size())
    throw InputError("neighbourhood: mask size differs from the point count");
  if (window.half_window < 1 || window.half_window > 64)
    throw InputError("neighbourhood: half_window must be in [1, 64]");
  if (window.max_candidates < 0) throw InputError("neighbourhood: max_candidates must be >= 0 (0 = whole window)");
  NeighbourLists out;
  out.k = k;
  out.index.assign(points.size() * std::size_t(k), -1);
  out.count.assign(points.size(), 0);
  const int w = window.half_window;
  const float max_d2 = window.max_distance * window.max_distance;
  const bool wrap = window.wrap_columns && width > 2 * w + 1;
  // Padded structure-of-arrays copy: w extra columns on each side (the wrapped-around columns, or
  // NaN) and w NaN rows above and below; deselected and no-return points are NaN too. Every window
  // is then a fixed set of offsets into contiguous memory, with no bounds, wrap or mask tests: a
  // NaN distance fails the radius test by itself.
  const int pw = width + 2 * w, ph = height + 2 * w;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> xs(std::size_t(pw) * ph, nan), ys(xs.size(), nan), zs(xs.size(), nan);
  std::vector<std::int32_t> ids(xs.size(), -1);  // cloud index of each padded pixel
  std::vector<std::int32_t> colmap(std::size_t(pw), -1);
  for (int pc = 0; pc < pw; ++pc) {
    int cc = pc - w;
    if (cc < 0 || cc >= width) {
      if (!wrap) continue;
      cc = cc < 0 ? cc + width : cc - width;
    }
    colmap[std::size_t(pc)] = cc;
  }
  // Each row's pixels once (the selection test per pixel, not per padded copy), then its wrapped
  // columns from the padded row itself.
  for (int r = 0; r < height; ++r) {
    const std::size_t row = std::size_t(r + w) * pw, first = std::size_t(r) * width;
    detail::row_coordinates(points.data()->data() + 3 * first, std::size_t(width),
                            mask.empty() ? nullptr : mask.data() + first, std::int32_t(first), xs.data() + row + w,
                            ys.data() + row + w, zs.data() + row + w, ids.data() + row + w);
    for (int pc = 0; pc < pw; ++pc) {
      if (pc >= w && pc < w + width) continue;
      const int cc = colmap[std::size_t(pc)];
      if (cc < 0) continue;
      const std::size_t q = row + std::size_t(pc), from = row + std::size_t(cc + w);
      xs[q] = xs[from], ys[q] = ys[from], zs[q] = zs[from], ids[q] = ids[from];
    }
  }
  // Window offsets angularly nearest first, so that the first k - 1 candidates are usually the
  // final ones and replacements are rare, and so that max_candidates keeps the nearest. Angles use
  // the image's own pixel pitch: an OS1-128 has rows twice as close as its columns (0.35 deg
  // against 0.7 deg), so a pixel two rows away is as near as one a column away. The centre
  // (offset 0) is left out: the point itself is always first.
  const Eigen::Vector2f pitch = pixel_pitch(xs, ys, zs, pw, w, width, height);
  struct Offset {
    std::ptrdiff_t padded;  // into xs/ys/zs
    float d2;               // squared angular distance, in units of the pitch
  };
  std::vector<Offset> spiral;
  for (int dr = -w; dr <= w; ++dr)
    for (int dc = -w; dc <= w; ++dc)
      if (dr != 0 || dc != 0)
        spiral.push_back({std::ptrdiff_t(dr) * pw + dc, (dr * pitch.x()) * (dr * pitch.x()) + (dc * pitch.y()) * (dc * pitch.y())});
  std::stable_sort(spiral.begin(), spiral.end(), [](const Offset& a, const Offset& b) { return a.d2 < b.d2; });
  if (window.max_candidates > 0 && std::size_t(window.max_candidates) < spiral.size())
    spiral.resize(std::size_t(window.max_candidates));
  const std::size_t ns = spiral.size();
  std::vector<std::ptrdiff_t> offs(ns);
  for (std::size_t s = 0; s < ns; ++s) offs[s] = spiral[s].padded;
  // Each window pair's distance once, for both of its points: a plane of distances per forward
  // offset f (a later pixel: below, or right of, the centre), and a candidate -f of a centre q reads
  // forward f's entry at its neighbour q - f (|a - b| and |b - a| are the same bits).
  struct Source {
    std::size_t plane;    // forward offset's plane
    std::ptrdiff_t shift; // 0 forward; the candidate's (negative) offset backward
  };
  std::vector<std::ptrdiff_t> forward;
  std::vector<Source> source(ns);
  for (std::size_t s = 0; s < ns; ++s) {
    const std::ptrdiff_t f = offs[s] > 0 ? offs[s] : -offs[s];  // |dc| <= w < pw / 2: the row's sign
    const auto it = std::find(forward.begin(), forward.end(), f);
    source[s] = {std::size_t(it - forward.begin()), offs[s] > 0 ? 0 : offs[s]};
    if (it == forward.end()) forward.push_back(f);
  }
  const bool vector_select = ns <= std::size_t(detail::kNearestMaxCandidates) && k >= 2 && k - 1 <= detail::kNearestMaxKeep;
  // A chunk of rows computes its planes over its padded rows and the w above (its centres'
  // backward candidates), all columns: a few rows twice, against every distance twice.
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 16), [&](const tbb::blocked_range<int>& rows) {
    const std::size_t base = std::size_t(rows.begin()) * pw;  // padded row r0 + w - w
    const std::size_t len = std::size_t(rows.end() - rows.begin() + w) * pw;
    // Not zeroed where written. The vector selection reads up to a group of lanes past a row's
    // end (results unused): the last plane's tail and a group's slack are zeroed for it.
    const std::size_t size = forward.size() * len + detail::kNearestLanes;
    const auto plane_buffer = std::make_unique_for_overwrite<float[]>(size);
    float* planes = plane_buffer.get();
    for (std::size_t f = 0; f < forward.size(); ++f) {
      const std::size_t n = std::min(len, xs.size() - base - std::size_t(forward[f]));
      detail::offset_distances(xs.data() + base, ys.data() + base, zs.data() + base, forward[f], n, planes + f * len);
      std::fill(planes + f * len + n, planes + (f + 1) * len, 0.0f);
    }
    std::fill(planes + forward.size() * len, planes + size, 0.0f);
    std::vector<const float*> dist(ns);  // candidate s's distance for column c: dist[s][c]
    for (int r = rows.begin(); r < rows.end(); ++r) {
      const std::size_t centre = std::size_t(r + w) * pw + w - base;
      for (std::size_t s = 0; s < ns; ++s)
        dist[s] = planes + source[s].plane * len + std::ptrdiff_t(centre) + source[s].shift;
      const WindowRow row{dist.data(), xs.data() + std::size_t(r + w) * pw + w, ids.data() + std::size_t(r + w) * pw + w,
                          offs.data(), ns, width, std::size_t(r) * width};
      if (vector_select) nearest_of_row(row, k, max_d2, out);
      else nearest_of_row_scalar(row, k, max_d2, out);
    }
  });
  return out;
}

NeighbourLists knn_kdtree(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask, int k) {
  check_k(k);
  KdTree tree(points, mask);
  NeighbourLists out;
  out.k = k;
  out.index.assign(points.size() * std::size_t(k), -1);
  out.count.assign(points.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 2048),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      std::vector<float> d2(static_cast<std::size_t>(k));
                      for (std::size_t i = range.begin(); i < range.end(); ++i) {
                        if (!selected(points, mask, i)) continue;
                        std::int32_t* idx = out.index.data() + i * std::size_t(k);
                        std::size_t n = tree.knn(points[i], k, idx, d2.data());
                        // Duplicate points may tie with the query; keep the query first regardless.
                        // With more than k copies of its position the query may not be listed at
                        // all: any k copies are nearest, so it takes the first slot.
                        bool listed = idx[0] == std::int32_t(i);
                        for (std::size_t j = 1; j < n; ++j)
                          if (idx[j] == std::int32_t(i)) std::swap(idx[0], idx[j]), listed = true;
                        if (!listed && n > 0) idx[0] = std::int32_t(i);
                        out.count[i] = std::uint16_t(n);
                      }
                    });
  return out;
}

}  // namespace trussseg
