#include "trussseg/seg/ransac_plane.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "plane_inliers.hpp"
#include "trussseg/core/error.hpp"

namespace trussseg {
namespace {

Eigen::Vector4f oriented(Eigen::Vector3f n, float d) {
  if (d < 0) n = -n, d = -d;
  return Eigen::Vector4f(n.x(), n.y(), n.z(), d);
}

}  // namespace

PlaneFit fit_plane_least_squares(std::span<const Eigen::Vector3f> points) {
  PlaneFit fit;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const auto& p : points)
    if (p.allFinite()) mean += p.cast<double>(), ++n;
  if (n < 3) return fit;
  mean /= double(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points)
    if (p.allFinite()) {
      const Eigen::Vector3d d = p.cast<double>() - mean;
      cov.noalias() += d * d.transpose();
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d normal = es.eigenvectors().col(0).normalized();
  if (!normal.allFinite()) return fit;
  fit.plane = oriented(normal.cast<float>(), float(-normal.dot(mean)));
  fit.found = true;
  fit.inliers = n;
  return fit;
}

PlaneFit fit_plane_ransac(std::span<const Eigen::Vector3f> points, const RansacPlaneConfig& config) {
  if (!(config.distance_threshold > 0) || !std::isfinite(config.distance_threshold))
    throw InputError("ransac_threshold: must be a positive number of metres");
  if (config.iterations < 1) throw InputError("ransac_iterations: must be >= 1");
  if (config.score_sample < 0) throw InputError("ransac_score_sample: must be >= 0");
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(points.size());
  for (const auto& p : points)
    if (p.allFinite()) pts.push_back(p);
  PlaneFit best;
  if (pts.size() < 3) return best;

  std::vector<Eigen::Vector3f> sample;
  const std::size_t m = config.score_sample > 0 ? std::min<std::size_t>(pts.size(), config.score_sample) : pts.size();
  if (m == pts.size()) {
    sample = pts;
  } else {
    const double stride = double(pts.size()) / double(m);
    for (std::size_t i = 0; i < m; ++i) sample.push_back(pts[std::size_t(double(i) * stride)]);
  }

  // Structure of arrays: the scoring loop, which dominates the cost, vectorizes over points.
  std::vector<float> sx(sample.size()), sy(sample.size()), sz(sample.size());
  for (std::size_t t = 0; t < sample.size(); ++t) sx[t] = sample[t].x(), sy[t] = sample[t].y(), sz[t] = sample[t].z();

  // mt19937_64's sequence is fixed by the standard; the modulo mapping (not a std distribution,
  // whose algorithm differs between standard libraries) keeps draws identical everywhere.
  std::mt19937_64 rng(config.seed);
  const float thr = config.distance_threshold;
  std::size_t best_score = 0;
  Eigen::Vector4f best_plane(0, 0, 1, 0);
  bool any = false;
  for (int it = 0; it < config.iterations; ++it) {
    const std::size_t a = rng() % pts.size(), b = rng() % pts.size(), c = rng() % pts.size();
    if (a == b || b == c || a == c) continue;
    Eigen::Vector3f n = (pts[b] - pts[a]).cross(pts[c] - pts[a]);
    const float len = n.norm();
    if (!(len > 1e-9f)) continue;  // collinear sample
    n /= len;
    const float d = -n.dot(pts[a]);
    const std::size_t score =
        detail::count_near_plane(sx.data(), sy.data(), sz.data(), sx.size(), n.x(), n.y(), n.z(), d, thr);
    if (!any || score > best_score) {
      best_score = score;
      best_plane = oriented(n, d);
      any = true;
    }
  }
  if (!any) return best;

  auto count_inliers = [&](const Eigen::Vector4f& pl) {
    std::size_t k = 0;
    for (const auto& p : pts) k += std::abs(plane_distance(pl, p)) <= thr;
    return k;
  };
  best.plane = best_plane;
  best.found = true;
  best.inliers = count_inliers(best_plane);
  if (config.refine) {
    std::vector<Eigen::Vector3f> in;
    in.reserve(best.inliers);
    for (const auto& p : pts)
      if (std::abs(plane_distance(best_plane, p)) <= thr) in.push_back(p);
    // PCL semantics: the refit replaces the hypothesis. Maximum consensus alone lets a slab slide
    // up to a threshold off the ground to swallow more of the structure; the least-squares fit,
    // dominated by the ground, pulls it back.
    PlaneFit ls = fit_plane_least_squares(in);
    if (ls.found) best.plane = ls.plane, best.inliers = count_inliers(ls.plane);
  }
  return best;
}

PlaneFit refine_plane_to_densest_layer(std::span<const Eigen::Vector3f> points, const Eigen::Vector4f& plane,
                                       float threshold, float band) {
  PlaneFit fit;
  fit.plane = plane;
  fit.found = true;
  if (!(threshold > 0) || !(band > 0)) return fit;
  constexpr float bin = 0.02f;
  const int bins = std::max(1, int(std::ceil(2 * threshold / bin)));
  std::vector<int> hist(std::size_t(bins), 0);
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    const float h = plane_distance(plane, p);
    if (std::abs(h) > threshold) continue;
    hist[std::size_t(std::clamp(int((h + threshold) / bin), 0, bins - 1))]++;
  }
  const int peak = int(std::max_element(hist.begin(), hist.end()) - hist.begin());
  if (hist[std::size_t(peak)] < 3) return fit;
  Eigen::Vector4f current = plane;
  current[3] -= -threshold + (float(peak) + 0.5f) * bin;  // plane through the peak layer
  std::vector<Eigen::Vector3f> layer;
  for (int pass = 0; pass < 2; ++pass) {
    layer.clear();
    for (const auto& p : points)
      if (p.allFinite() && std::abs(plane_distance(current, p)) <= band) layer.push_back(p);
    const PlaneFit ls = fit_plane_least_squares(layer);
    if (!ls.found) break;
    // Keep the orientation of the input plane (least squares may return the flipped normal).
    current = ls.plane.head<3>().dot(current.head<3>()) < 0 ? Eigen::Vector4f(-ls.plane) : ls.plane;
  }
  fit.plane = current;
  fit.inliers = 0;
  for (const auto& p : points) fit.inliers += p.allFinite() && std::abs(plane_distance(current, p)) <= threshold;
  return fit;
}

}  // namespace trussseg
