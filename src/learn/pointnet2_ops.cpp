#include "trussseg/learn/pointnet2_ops.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <tbb/parallel_for.h>

namespace trussseg::learn {

namespace {

/// Points bucketed into a dense grid of cubic cells by a counting sort: cell c holds
/// order[start[c] .. start[c + 1]), in increasing point index. The searches below visit cells
/// near a query instead of every point, and get exactly the brute force's answers because they
/// rank candidates by the same (distance, index) keys and only stop once no unvisited cell can
/// hold a closer point.
class CellGrid {
 public:
  /// Cells of side at least `side`, enlarged until the grid has at most `max_cells` cells.
  CellGrid(std::span<const Eigen::Vector3f> points, float side, std::size_t max_cells) {
    Eigen::Vector3f lo = points[0], hi = points[0];
    for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    origin_ = lo;
    // Float rounding of the cell coordinates: a cell index is off by at most this many metres.
    slack_ = 16 * FLT_EPSILON * std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
    side_ = side * (1 + 1e-3f) + 4 * slack_;
    for (;;) {
      std::size_t cells = 1;
      for (int a = 0; a < 3; ++a) {
        dims_[a] = std::int64_t(std::floor(double(hi[a] - lo[a]) / double(side_))) + 1;
        cells = cells > max_cells ? cells : cells * std::size_t(dims_[a]);
      }
      if (cells <= max_cells) break;
      side_ *= 1.26f;  // about twice fewer cells per step
    }
    start_.assign(std::size_t(dims_[0] * dims_[1] * dims_[2]) + 1, 0);
    std::vector<std::uint32_t> cell(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto c = clamped(points[i]);
      cell[i] = std::uint32_t(id(c[0], c[1], c[2]));
      ++start_[cell[i] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.resize(points.size());
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i) order_[fill[cell[i]]++] = std::uint32_t(i);
  }

  float side() const { return side_; }
  float slack() const { return slack_; }
  std::int64_t dim(int a) const { return dims_[std::size_t(a)]; }

  /// Cell coordinates of p, not clamped: a query may lie outside the grid (saturated far away).
  std::array<std::int64_t, 3> cell_of(const Eigen::Vector3f& p) const {
    std::array<std::int64_t, 3> c;
    for (int a = 0; a < 3; ++a) {
      const double v = std::floor(double(p[a] - origin_[a]) / double(side_));
      c[std::size_t(a)] = std::int64_t(std::clamp(v, -double(1 << 30), double(1 << 30)));
    }
    return c;
  }

  /// Calls f(point index) for every point of cell (x, y, z), which must lie inside the grid.
  template <class F>
  void for_each_in(std::int64_t x, std::int64_t y, std::int64_t z, F&& f) const {
    const std::size_t c = id(x, y, z);
    for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k) f(order_[k]);
  }

 private:
  std::array<std::int64_t, 3> clamped(const Eigen::Vector3f& p) const {
    auto c = cell_of(p);
    for (int a = 0; a < 3; ++a) c[std::size_t(a)] = std::clamp<std::int64_t>(c[std::size_t(a)], 0, dims_[std::size_t(a)] - 1);
    return c;
  }
  std::size_t id(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return std::size_t((x * dims_[1] + y) * dims_[2] + z);
  }

  Eigen::Vector3f origin_;
  float side_ = 0, slack_ = 0;
  std::array<std::int64_t, 3> dims_{1, 1, 1};
  std::vector<std::uint32_t> start_, order_;
};

/// Below these sizes the brute force is as fast as building a grid.
constexpr std::size_t kGridMinPoints = 64;
/// Cells of a grid per point it holds at most: bounds the grid's memory to a few words per point.
constexpr std::size_t kCellsPerPoint = 8;

std::size_t max_cells(std::size_t points) { return std::max<std::size_t>(4096, kCellsPerPoint * points); }

bool all_finite(std::span<const Eigen::Vector3f> p) {
  return std::all_of(p.begin(), p.end(), [](const Eigen::Vector3f& v) { return v.allFinite(); });
}

/// The brute force's fallback for a centre with no point in its ball: its nearest point (lowest
/// index among equals).
std::int64_t nearest_point(std::span<const Eigen::Vector3f> points, const Eigen::Vector3f& c) {
  std::size_t nearest = 0;
  float nearest_d = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const float d = (points[i] - c).squaredNorm();
    if (d < nearest_d) nearest_d = d, nearest = i;
  }
  return std::int64_t(nearest);
}

/// Inverse-distance weights of three squared distances; repeats the nearest with fewer than 3.
void finish_three_nn(std::array<float, 3> d, std::array<std::int64_t, 3> idx, ThreeNN& r, std::size_t t) {
  for (int k = 1; k < 3; ++k)
    if (!std::isfinite(d[std::size_t(k)])) d[std::size_t(k)] = d[std::size_t(k - 1)], idx[std::size_t(k)] = idx[std::size_t(k - 1)];
  std::array<float, 3> w;
  float sum = 0;
  for (int k = 0; k < 3; ++k) sum += (w[std::size_t(k)] = 1.f / (std::sqrt(d[std::size_t(k)]) + 1e-8f));
  for (int k = 0; k < 3; ++k) w[std::size_t(k)] /= sum;
  r.index[t] = idx;
  r.weight[t] = w;
}

/// Keeps the three smallest (distance, index) keys seen, in increasing order.
struct Best3 {
  std::array<float, 3> d{std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
                         std::numeric_limits<float>::infinity()};
  std::array<std::int64_t, 3> idx{0, 0, 0};
  /// Empty slots hold an infinite distance, which every finite one beats whatever the index.
  bool below(std::size_t k, float q, std::int64_t s) const { return q < d[k] || (q == d[k] && s < idx[k]); }
  void add(float q, std::int64_t s) {
    if (!(q < std::numeric_limits<float>::infinity()) || !below(2, q, s)) return;
    if (below(0, q, s)) {
      d = {q, d[0], d[1]};
      idx = {s, idx[0], idx[1]};
    } else if (below(1, q, s)) {
      d = {d[0], q, d[1]};
      idx = {idx[0], s, idx[1]};
    } else {
      d[2] = q;
      idx[2] = s;
    }
  }
};

}  // namespace

std::vector<std::int64_t> farthest_point_sample(std::span<const Eigen::Vector3f> points, int m) {
  const std::size_t n = points.size();
  const std::size_t count = std::min<std::size_t>(n, std::size_t(std::max(m, 0)));
  std::vector<std::int64_t> chosen;
  chosen.reserve(count);
  if (count == 0) return chosen;
  // Coordinates as separate arrays so that the distance update runs in SIMD lanes; the squared
  // distance is summed as Eigen's squaredNorm() of a Vector3f sums it, x^2 + (y^2 + z^2), so the
  // picks are those of the per-point loop (tested against it).
  using Array = Eigen::ArrayXf;
  Array x(n), y(n), z(n), dist = Array::Constant(Eigen::Index(n), std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < n; ++i) x[Eigen::Index(i)] = points[i].x(), y[Eigen::Index(i)] = points[i].y(), z[Eigen::Index(i)] = points[i].z();
  Eigen::Index current = 0;
  for (std::size_t k = 0; k < count; ++k) {
    chosen.push_back(std::int64_t(current));
    const float cx = x[current], cy = y[current], cz = z[current];
    dist = dist.min((x - cx).square() + ((y - cy).square() + (z - cz).square()));
    // The first point that reaches the maximum, as the per-point loop's strict comparison picks.
    const float best = dist.maxCoeff();
    Eigen::Index next = 0;
    while (dist[next] != best) ++next;
    current = next;
  }
  return chosen;
}

std::vector<std::int64_t> ball_query(std::span<const Eigen::Vector3f> points,
                                     std::span<const Eigen::Vector3f> centres, float radius, int nsample) {
  std::vector<std::int64_t> out(centres.size() * std::size_t(nsample));
  if (points.empty() || centres.empty() || nsample < 1) return out;
  const float r2 = radius * radius;
  const bool grid_ok = points.size() >= kGridMinPoints && std::isfinite(radius) && radius > 0 &&
                       all_finite(points) && all_finite(centres);
  if (!grid_ok) {
    tbb::parallel_for(std::size_t(0), centres.size(), [&](std::size_t c) {
      std::int64_t* row = out.data() + c * std::size_t(nsample);
      int found = 0;
      for (std::size_t i = 0; i < points.size() && found < nsample; ++i)
        if ((points[i] - centres[c]).squaredNorm() <= r2) row[found++] = std::int64_t(i);
      if (found == 0) row[found++] = nearest_point(points, centres[c]);
      for (int k = found; k < nsample; ++k) row[k] = row[0];
    });
    return out;
  }
  // Cells at least one radius wide: a ball lies in the 3 x 3 x 3 cells around its centre's.
  const CellGrid grid(points, radius, max_cells(points.size()));
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, centres.size(), 64), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<std::uint32_t> hits;
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      std::int64_t* row = out.data() + c * std::size_t(nsample);
      const Eigen::Vector3f& q = centres[c];
      const auto cc = grid.cell_of(q);
      hits.clear();
      for (std::int64_t x = std::max<std::int64_t>(cc[0] - 1, 0); x <= std::min(cc[0] + 1, grid.dim(0) - 1); ++x)
        for (std::int64_t y = std::max<std::int64_t>(cc[1] - 1, 0); y <= std::min(cc[1] + 1, grid.dim(1) - 1); ++y)
          for (std::int64_t z = std::max<std::int64_t>(cc[2] - 1, 0); z <= std::min(cc[2] + 1, grid.dim(2) - 1); ++z)
            grid.for_each_in(x, y, z, [&](std::uint32_t i) {
              if ((points[i] - q).squaredNorm() <= r2) hits.push_back(i);
            });
      // The brute force keeps the lowest indices in the ball, in index order.
      const std::size_t keep = std::min(hits.size(), std::size_t(nsample));
      std::partial_sort(hits.begin(), hits.begin() + std::ptrdiff_t(keep), hits.end());
      int found = int(keep);
      for (std::size_t k = 0; k < keep; ++k) row[k] = std::int64_t(hits[k]);
      if (found == 0) row[found++] = nearest_point(points, q);
      for (int k = found; k < nsample; ++k) row[k] = row[0];
    }
  });
  return out;
}

ThreeNN three_nn(std::span<const Eigen::Vector3f> sources, std::span<const Eigen::Vector3f> targets) {
  ThreeNN r;
  r.index.resize(targets.size());
  r.weight.resize(targets.size());
  if (sources.empty()) return r;
  if (sources.size() < kGridMinPoints || !all_finite(sources) || !all_finite(targets)) {
    tbb::parallel_for(std::size_t(0), targets.size(), [&](std::size_t t) {
      Best3 b;
      for (std::size_t s = 0; s < sources.size(); ++s) b.add((sources[s] - targets[t]).squaredNorm(), std::int64_t(s));
      finish_three_nn(b.d, b.idx, r, t);
    });
    return r;
  }
  // About one source per cell of the bounding box; the search grows cubic shells of cells around
  // the target's cell until the third distance is below what any point outside them can have.
  Eigen::Vector3f lo = sources[0], hi = sources[0];
  for (const auto& p : sources) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3f extent = (hi - lo).cwiseMax(1e-6f);
  const float side = std::cbrt(extent.x() * extent.y() * extent.z() / float(sources.size()));
  const CellGrid grid(sources, std::max(side, 1e-6f), max_cells(sources.size()));
  const std::int64_t reach = std::max({grid.dim(0), grid.dim(1), grid.dim(2)});
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, targets.size(), 256), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t t = range.begin(); t != range.end(); ++t) {
      const Eigen::Vector3f& q = targets[t];
      const auto c = grid.cell_of(q);
      // Shells below the distance (in cells) from the target's cell to the grid are empty.
      std::int64_t k0 = 0;
      for (int a = 0; a < 3; ++a)
        k0 = std::max({k0, -c[std::size_t(a)], c[std::size_t(a)] - (grid.dim(a) - 1)});
      Best3 b;
      for (std::int64_t k = k0; k <= k0 + reach; ++k) {
        const std::int64_t x0 = std::max<std::int64_t>(c[0] - k, 0), x1 = std::min(c[0] + k, grid.dim(0) - 1);
        const std::int64_t y0 = std::max<std::int64_t>(c[1] - k, 0), y1 = std::min(c[1] + k, grid.dim(1) - 1);
        const std::int64_t z0 = std::max<std::int64_t>(c[2] - k, 0), z1 = std::min(c[2] + k, grid.dim(2) - 1);
        for (std::int64_t x = x0; x <= x1; ++x)
          for (std::int64_t y = y0; y <= y1; ++y) {
            const bool inner_xy = std::abs(x - c[0]) < k && std::abs(y - c[1]) < k;
            for (std::int64_t z = z0; z <= z1; ++z) {
              // Only the shell: cells at Chebyshev distance exactly k.
              if (inner_xy && std::abs(z - c[2]) < k) {
                z = std::min(z1, c[2] + k - 1);
                continue;
              }
              grid.for_each_in(x, y, z, [&](std::uint32_t s) { b.add((sources[s] - q).squaredNorm(), std::int64_t(s)); });
            }
          }
        // Every unvisited source is at least k cells (less the rounding slack) away on some axis.
        const float bound = float(k) * grid.side() - 2 * grid.slack() - 1e-3f * grid.side();
        if (std::isfinite(b.d[2]) && bound > 0 && b.d[2] < bound * bound) break;
      }
      finish_three_nn(b.d, b.idx, r, t);
    }
  });
  return r;
}

}  // namespace trussseg::learn
