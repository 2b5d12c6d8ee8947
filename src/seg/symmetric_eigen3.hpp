#pragma once
// Eigen-decomposition of a symmetric 3x3 matrix in single precision, closed form, for the per-point
// PCA of the normal estimation (one call per point of every scan).
//
// Eigen's SelfAdjointEigenSolver::computeDirect in double precision was a quarter of the improved
// mode's time: it scales the matrix, solves the characteristic cubic with atan2, sin and cos in
// double, and builds all three eigenvectors. Here the cubic is solved with one acos and one cos in
// float, and only the eigenvectors a caller asks for are built, from cross products of the rows of
// (A - λI). Where two eigenvalues are too close for that to be accurate in float (nearly repeated
// eigenvalues: a line-like or isotropic neighbourhood), Eigen's double-precision solver is used
// instead. Eigenvalues are within ~5e-5 of the largest one (absolute), eigenvectors within ~0.2 deg.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace trussseg::detail {

struct SymmetricEigen3 {
  Eigen::Vector3f values;     ///< ascending, clamped at 0 (a covariance is positive semi-definite)
  Eigen::Vector3f smallest;   ///< unit eigenvector of values[0]
  Eigen::Vector3f largest;    ///< unit eigenvector of values[2] (only if asked for)
};

/// Eigenvector of the eigenvalue `lambda` from the best-conditioned cross product of two rows of
/// (A - lambda I). Returns false when every cross product is too small relative to the matrix
/// scale, which means lambda is (nearly) repeated and its eigenvector is not well defined in float.
inline bool eigenvector_of(const Eigen::Matrix3f& a, float lambda, float scale2, Eigen::Vector3f& out) {
  const Eigen::Vector3f r0(a(0, 0) - lambda, a(0, 1), a(0, 2));
  const Eigen::Vector3f r1(a(0, 1), a(1, 1) - lambda, a(1, 2));
  const Eigen::Vector3f r2(a(0, 2), a(1, 2), a(2, 2) - lambda);
  const Eigen::Vector3f c01 = r0.cross(r1), c02 = r0.cross(r2), c12 = r1.cross(r2);
  const float n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  float best = n01;
  out = c01;
  if (n02 > best) best = n02, out = c02;
  if (n12 > best) best = n12, out = c12;
  // |r_i x r_j| is about (gap to the nearer other eigenvalue) x (gap to the farther one), and
  // scale2 about the square of the spread: this asks for a nearer gap above ~1 % of the spread.
  // The float cubic leaves eigenvalue errors up to ~3e-5 of the spread (acos near ±1), which
  // tilt the eigenvector by error/gap: at most ~0.2 deg here; nearer gaps go to the fallback.
  if (!(best > 1e-4f * scale2 * scale2)) return false;
  out /= std::sqrt(best);
  return true;
}

/// Fast path; false means "ill-conditioned here, use a double-precision solver".
inline bool symmetric_eigen3_fast(const Eigen::Matrix3f& a, bool want_largest, SymmetricEigen3& out) {
  const float q = a.trace() / 3.0f;
  const float b00 = a(0, 0) - q, b11 = a(1, 1) - q, b22 = a(2, 2) - q;
  const float p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0f * (a(0, 1) * a(0, 1) + a(0, 2) * a(0, 2) + a(1, 2) * a(1, 2))) / 6.0f;
  if (!(p2 > 0) || !std::isfinite(p2)) return false;
  const float p = std::sqrt(p2);
  // det(B)/2 with B = (A - qI)/p; in [-1, 1] up to rounding.
  const float det = b00 * (b11 * b22 - a(1, 2) * a(1, 2)) - a(0, 1) * (a(0, 1) * b22 - a(1, 2) * a(0, 2)) +
                    a(0, 2) * (a(0, 1) * a(1, 2) - b11 * a(0, 2));
  const float r = std::clamp(det / (2.0f * p2 * p), -1.0f, 1.0f);
  // Roots q + 2p cos(phi + 2πj/3), phi = acos(r)/3 in [0, π/3]; the smallest (j = 1) from
  // cos(phi + 2π/3) = -(cos phi + √3 sin phi)/2, which saves a second cosine.
  const float cp = std::cos(std::acos(r) / 3.0f);
  const float sp = std::sqrt(std::max(0.0f, 1.0f - cp * cp));
  const float l2 = q + 2.0f * p * cp;
  const float l0 = q - p * (cp + 1.7320508f * sp);
  const float l1 = 3.0f * q - l0 - l2;
  // The spread of the eigenvalues sets the scale of the cross products.
  const float scale2 = 6.0f * p2;
  if (!eigenvector_of(a, l0, scale2, out.smallest)) return false;
  if (want_largest && !eigenvector_of(a, l2, scale2, out.largest)) return false;
  out.values = Eigen::Vector3f(std::max(l0, 0.0f), std::max(l1, 0.0f), std::max(l2, 0.0f));
  return true;
}

/// The decomposition, by the fast path where it is well conditioned, else by Eigen in double.
inline SymmetricEigen3 symmetric_eigen3(const Eigen::Matrix3f& a, bool want_largest) {
  SymmetricEigen3 out;
  if (symmetric_eigen3_fast(a, want_largest, out)) return out;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(a.cast<double>());
  out.values = es.eigenvalues().cwiseMax(0.0).cast<float>();
  out.smallest = es.eigenvectors().col(0).cast<float>();
  out.largest = es.eigenvectors().col(2).cast<float>();
  return out;
}

}  // namespace trussseg::detail
