#include "trussseg/faces/face.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

namespace trussseg {

Face fit_face(std::span<const Eigen::Vector3f> points, std::span<const std::int32_t> indices,
              const Eigen::Vector3f& viewpoint, const FaceFitConfig& config, bool rough) {
  Face f;
  f.points = std::uint32_t(indices.size());
  if (indices.size() < 3) return f;
  // Double accumulation: faces are metres from the sensor and millimetres thin.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto i : indices) mean += points[i].cast<double>();
  mean /= double(indices.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto i : indices) {
    const Eigen::Vector3d d = points[i].cast<double>() - mean;
    cov.noalias() += d * d.transpose();
  }
  cov /= double(indices.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3f n = eig.eigenvectors().col(0).cast<float>();
  Eigen::Vector3f axis = eig.eigenvectors().col(2).cast<float>();
  if (n.dot(viewpoint - mean.cast<float>()) < 0) n = -n;
  f.normal = n.normalized();
  f.axis = axis.normalized();
  f.residual = float(std::sqrt(std::max(0.0, eig.eigenvalues()[0])));
  // Width from the spread, not the extent: the extremes of a sampled strip fall up to one point
  // spacing inside its edges and mixed pixels lie beyond them, while the 10th to 90th percentile
  // of a uniform strip of width w is 0.8 w.
  const float range = (mean.cast<float>() - viewpoint).norm();
  const float footprint =
      config.beam_exit_diameter + range * 2 * std::tan(0.5f * config.beam_divergence_deg * 3.14159265f / 180);
  const Eigen::Vector3f across = f.normal.cross(f.axis);
  std::vector<float> t;
  if (!rough) t.reserve(indices.size());
  float lo = INFINITY, hi = -INFINITY;
  for (const auto i : indices) {
    const Eigen::Vector3f d = points[i] - mean.cast<float>();
    lo = std::min(lo, f.axis.dot(d));
    hi = std::max(hi, f.axis.dot(d));
    if (!rough) t.push_back(across.dot(d));
  }
  const auto q = [&](double p) {
    const auto k = std::ptrdiff_t(p * double(t.size() - 1) + 0.5);
    std::nth_element(t.begin(), t.begin() + k, t.end());
    return t[std::size_t(k)];
  };
  const float spread = rough ? float(std::sqrt(12.0 * std::max(0.0, eig.eigenvalues()[1]))) : (q(0.9) - q(0.1)) / 0.8f;
  f.width = std::max(0.0f, spread - config.footprint_share * footprint);
  f.length = hi - lo;
  f.centre = mean.cast<float>() + f.axis * (0.5f * (lo + hi));
  return f;
}

}  // namespace trussseg
