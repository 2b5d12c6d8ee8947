#include "trussseg/seg/normals.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <string>

#include "symmetric_eigen3.hpp"
#include "trussseg/core/error.hpp"

namespace trussseg {
namespace {

// Four float lanes (GCC's and Clang's vector extension): SSE2 has them, so every build does.
using Lanes4 = float __attribute__((vector_size(4 * sizeof(float))));

void validate(const NormalsConfig& c) {
  if (c.k < 3 || c.k > 1024) throw InputError("normals: k must be in [3, 1024], got " + std::to_string(c.k));
  if (c.window < 1 || c.window > 64)
    throw InputError("normals: window must be in [1, 64], got " + std::to_string(c.window));
  if (c.window_candidates < 0) throw InputError("normals: window_candidates must be >= 0 (0 = whole window)");
  if (!(c.max_distance > 0) || !std::isfinite(c.max_distance))
    throw InputError("normals: max_distance must be a positive number of metres");
  if (!c.viewpoint.allFinite()) throw InputError("normals: viewpoint must be finite");
}

}  // namespace

NeighbourLists normal_neighbourhoods(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask,
                                     const NormalsConfig& config, int width, int height) {
  validate(config);
  if (!mask.empty() && mask.size() != points.size())
    throw InputError("normals: mask size differs from the point count");
  if (is_organized_layout(points.size(), width, height))
    return knn_range_image(points, mask, width, height, config.k,
                           RangeImageWindow{config.window, config.max_distance, config.wrap_columns, config.window_candidates});
  return knn_kdtree(points, mask, config.k);
}

Normals normals_from_neighbourhoods(std::span<const Eigen::Vector3f> points, const NeighbourLists& lists,
                                    const Eigen::Vector3f& viewpoint, std::vector<float>* spread_ratio,
                                    std::vector<Eigen::Vector3f>* main_axis) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Normals out;
  out.normal.assign(points.size(), Eigen::Vector3f::Constant(nan));
  out.curvature.assign(points.size(), nan);
  if (lists.count.size() != points.size()) throw InputError("normals: neighbour lists do not match the cloud");
  if (spread_ratio) spread_ratio->assign(points.size(), nan);
  if (main_axis) main_axis->assign(points.size(), Eigen::Vector3f::Constant(nan));
  const bool want_axis = main_axis != nullptr;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& range) {
    // The covariances of up to kSize points with a neighbourhood are gathered into one block and
    // decomposed together (SIMD lanes), then each point's results are written out.
    constexpr int kSize = detail::Eigen3Block::kSize;
    detail::Eigen3Block block;
    std::size_t member[kSize];
    int filled = 0;
    auto flush = [&] {
      for (int b = filled; b < kSize; ++b)  // idle lanes: a well-conditioned matrix, results unused
        block.a00[b] = 1, block.a11[b] = 2, block.a22[b] = 3, block.a01[b] = block.a02[b] = block.a12[b] = 0;
      detail::symmetric_eigen3_block(block, want_axis);
      for (int b = 0; b < filled; ++b) {
        const std::size_t i = member[b];
        detail::SymmetricEigen3 es;
        if (block.ok[b]) {
          es.values = {block.l0[b], block.l1[b], block.l2[b]};
          es.smallest = {block.sx[b], block.sy[b], block.sz[b]};
          es.largest = {block.gx[b], block.gy[b], block.gz[b]};
        } else {
          Eigen::Matrix3f cov;
          cov << block.a00[b], block.a01[b], block.a02[b], block.a01[b], block.a11[b], block.a12[b], block.a02[b],
              block.a12[b], block.a22[b];
          es = detail::symmetric_eigen3_double(cov);
        }
        const Eigen::Vector3f& ev = es.values;  // ascending
        const float total = ev.sum();
        Eigen::Vector3f normal = es.smallest;
        if (!(total > 0) || !normal.allFinite() || normal.squaredNorm() < 0.5f) continue;
        normal.normalize();
        if (normal.dot(viewpoint - points[i]) < 0) normal = -normal;
        out.normal[i] = normal;
        out.curvature[i] = ev[0] / total;
        if (spread_ratio) (*spread_ratio)[i] = ev[2] > 0 ? ev[1] / ev[2] : 0.0f;
        if (main_axis) (*main_axis)[i] = es.largest;
      }
      filled = 0;
    };
    for (std::size_t i = range.begin(); i < range.end(); ++i) {
      auto nb = lists.of(i);
      if (nb.size() < 3) continue;
      // Centring on the point itself keeps the sums at the centimetre scale of the neighbourhood,
      // so single precision accumulates them without losing the spread that defines the normal
      // (raw coordinates tens of metres away would); the solver falls back to double precision
      // only where eigenvalues nearly coincide (see symmetric_eigen3.hpp).
      const Eigen::Vector3f origin = points[i];
      // The point's own entry adds exact zeros (p - p = +0) to sums that start at +0: skipped.
      // The nine sums in three 4-lane vectors, (sx sy sz), (sxx sxy sxz), (syy syz szz): each lane
      // adds the same products in the same order as nine scalar sums would.
      const Lanes4 o = {origin.x(), origin.y(), origin.z(), 0.0f};
      Lanes4 s = {}, xs = {}, yzs = {};
      for (std::int32_t j : lists.others(i)) {
        const Eigen::Vector3f& p = points[std::size_t(j)];
        const Lanes4 d = Lanes4{p.x(), p.y(), p.z(), 0.0f} - o;
        s += d;
        xs += __builtin_shufflevector(d, d, 0, 0, 0, 3) * d;
        yzs += __builtin_shufflevector(d, d, 1, 1, 2, 3) * __builtin_shufflevector(d, d, 1, 2, 2, 3);
      }
      const float sx = s[0], sy = s[1], sz = s[2], sxx = xs[0], sxy = xs[1], sxz = xs[2];
      const float syy = yzs[0], syz = yzs[1], szz = yzs[2];
      const float inv = 1.0f / float(nb.size());
      const float mx = sx * inv, my = sy * inv, mz = sz * inv;
      block.a00[filled] = sxx * inv - mx * mx, block.a01[filled] = sxy * inv - mx * my;
      block.a02[filled] = sxz * inv - mx * mz, block.a11[filled] = syy * inv - my * my;
      block.a12[filled] = syz * inv - my * mz, block.a22[filled] = szz * inv - mz * mz;
      member[filled++] = i;
      if (filled == kSize) flush();
    }
    if (filled > 0) flush();
  });
  return out;
}

Normals estimate_normals(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask,
                         const NormalsConfig& config, int width, int height) {
  return normals_from_neighbourhoods(points, normal_neighbourhoods(points, mask, config, width, height),
                                     config.viewpoint);
}

Normals estimate_normals(std::span<const Eigen::Vector3f> points, const NormalsConfig& config, int width,
                         int height) {
  return estimate_normals(points, std::span<const std::uint8_t>{}, config, width, height);
}

}  // namespace trussseg
