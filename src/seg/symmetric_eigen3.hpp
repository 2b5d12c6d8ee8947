#pragma once
// Eigen-decomposition of a symmetric 3x3 matrix in single precision, closed form, for the per-point
// PCA of the normal estimation (one call per point of every scan).
//
// Eigen's SelfAdjointEigenSolver::computeDirect in double precision was a quarter of the improved
// mode's time: it scales the matrix, solves the characteristic cubic with atan2, sin and cos in
// double, and builds all three eigenvectors. Here the cubic is solved in float with a polynomial in
// place of acos and cos, and only the eigenvectors a caller asks for are built, from cross products
// of the rows of (A - λI), without branches, so that a block of matrices is solved in SIMD lanes. Where two eigenvalues are too close for that to be accurate in float (nearly repeated
// eigenvalues: a line-like or isotropic neighbourhood), Eigen's double-precision solver is used
// instead. Eigenvalues are within ~5e-5 of the largest one (absolute), eigenvectors within ~0.2 deg.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "vector_clones.hpp"

namespace trussseg::detail {

struct SymmetricEigen3 {
  Eigen::Vector3f values;     ///< ascending, clamped at 0 (a covariance is positive semi-definite)
  Eigen::Vector3f smallest;   ///< unit eigenvector of values[0]
  Eigen::Vector3f largest;    ///< unit eigenvector of values[2] (only if asked for)
};

/// cos(acos(r) / 3) for r in [-1, 1], the cosine the cubic's roots need, without acos and cos:
/// with t = sqrt((1 + r) / 2), acos(r) = 2 acos(t), and cos(2/3 acos(t)) is smooth on [0, 1], so a
/// degree-7 polynomial in t (Chebyshev interpolation, coefficients rounded to float) gives it to
/// 1.3e-7, the rounding of a float near 1. Branch-free, so a loop of it vectorizes (libm's acosf
/// and cosf do not, and were a fifth of the normal estimation).
inline float cos_third_acos(float r) {
  const float t = std::sqrt(max_value(0.0f, 0.5f * (1.0f + r)));
  return 0.5f + t * (5.773469210e-01f +
                     t * (-1.110385135e-01f +
                          t * (5.284141004e-02f +
                               t * (-3.023539670e-02f + t * (1.604728028e-02f + t * (-6.089345552e-03f + t * 1.127636293e-03f))))));
}

/// Eigenvector (x, y, z) of the eigenvalue `lambda` of the symmetric matrix (a00 a01 a02; a11 a12;
/// a22) from the best-conditioned cross product of two rows of (A - lambda I). Returns false when
/// every cross product is too small relative to the matrix scale, which means lambda is (nearly)
/// repeated and its eigenvector is not well defined in float. Branch-free (selects only).
inline bool eigenvector_of(float a00, float a01, float a02, float a11, float a12, float a22, float lambda,
                           float scale2, float& x, float& y, float& z) {
  const float r0x = a00 - lambda, r0y = a01, r0z = a02;
  const float r1x = a01, r1y = a11 - lambda, r1z = a12;
  const float r2x = a02, r2y = a12, r2z = a22 - lambda;
  const float c01x = r0y * r1z - r0z * r1y, c01y = r0z * r1x - r0x * r1z, c01z = r0x * r1y - r0y * r1x;
  const float c02x = r0y * r2z - r0z * r2y, c02y = r0z * r2x - r0x * r2z, c02z = r0x * r2y - r0y * r2x;
  const float c12x = r1y * r2z - r1z * r2y, c12y = r1z * r2x - r1x * r2z, c12z = r1x * r2y - r1y * r2x;
  const float n01 = c01x * c01x + c01y * c01y + c01z * c01z;
  const float n02 = c02x * c02x + c02y * c02y + c02z * c02z;
  const float n12 = c12x * c12x + c12y * c12y + c12z * c12z;
  float best = n01;
  x = c01x, y = c01y, z = c01z;
  const bool take02 = n02 > best;
  best = take02 ? n02 : best;
  x = take02 ? c02x : x, y = take02 ? c02y : y, z = take02 ? c02z : z;
  const bool take12 = n12 > best;
  best = take12 ? n12 : best;
  x = take12 ? c12x : x, y = take12 ? c12y : y, z = take12 ? c12z : z;
  // |r_i x r_j| is about (gap to the nearer other eigenvalue) x (gap to the farther one), and
  // scale2 about the square of the spread: this asks for a nearer gap above ~1 % of the spread.
  // The float cubic leaves eigenvalue errors up to ~3e-5 of the spread (r near ±1), which tilt
  // the eigenvector by error/gap: at most ~0.2 deg here; nearer gaps go to the fallback.
  const bool ok = best > 1e-4f * scale2 * scale2;
  const float norm = std::sqrt(ok ? best : 1.0f);
  x /= norm, y /= norm, z /= norm;
  return ok;
}

/// The fast path for one matrix (upper triangle a00 .. a22), writing eigenvalues l0 <= l1 <= l2
/// (clamped at 0), the unit eigenvector s of l0 and, if kWantLargest, g of l2. Returns false
/// where it is ill-conditioned ("use a double-precision solver"); the outputs are then finite
/// garbage. Branch-free, for symmetric_eigen3_block.
template <bool kWantLargest>
inline bool symmetric_eigen3_lane(float a00, float a01, float a02, float a11, float a12, float a22, float& l0_out, float& l1_out, float& l2_out, float& sx, float& sy, float& sz,
                                  float& gx, float& gy, float& gz) {
  const float q = (a00 + a11 + a22) / 3.0f;
  const float b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  const float p2_raw = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0f * (a01 * a01 + a02 * a02 + a12 * a12)) / 6.0f;
  const bool conditioned = (p2_raw > 0) & (p2_raw <= std::numeric_limits<float>::max());  // & : no branch
  const float p2 = conditioned ? p2_raw : 1.0f;
  const float p = std::sqrt(p2);
  // det(B)/2 with B = (A - qI)/p; in [-1, 1] up to rounding.
  const float det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02);
  const float r = min_value(max_value(det / (2.0f * p2 * p), -1.0f), 1.0f);
  // Roots q + 2p cos(phi + 2πj/3), phi = acos(r)/3 in [0, π/3]; the smallest (j = 1) from
  // cos(phi + 2π/3) = -(cos phi + √3 sin phi)/2, which saves a second cosine.
  const float cp = cos_third_acos(r);
  const float sp = std::sqrt(max_value(0.0f, 1.0f - cp * cp));
  const float l2 = q + 2.0f * p * cp;
  const float l0 = q - p * (cp + 1.7320508f * sp);
  const float l1 = 3.0f * q - l0 - l2;
  // The spread of the eigenvalues sets the scale of the cross products.
  const float scale2 = 6.0f * p2;
  const bool ok_small = eigenvector_of(a00, a01, a02, a11, a12, a22, l0, scale2, sx, sy, sz);
  bool ok_large = true;
  if constexpr (kWantLargest) ok_large = eigenvector_of(a00, a01, a02, a11, a12, a22, l2, scale2, gx, gy, gz);
  l0_out = max_value(l0, 0.0f), l1_out = max_value(l1, 0.0f), l2_out = max_value(l2, 0.0f);
  return conditioned & ok_small & ok_large;
}

/// Fast path; false means "ill-conditioned here, use a double-precision solver".
inline bool symmetric_eigen3_fast(const Eigen::Matrix3f& a, bool want_largest, SymmetricEigen3& out) {
  auto lane = want_largest ? symmetric_eigen3_lane<true> : symmetric_eigen3_lane<false>;
  return lane(a(0, 0), a(0, 1), a(0, 2), a(1, 1), a(1, 2), a(2, 2), out.values[0], out.values[1], out.values[2],
              out.smallest[0], out.smallest[1], out.smallest[2], out.largest[0], out.largest[1], out.largest[2]);
}

/// Eigen's solver in double precision, for the matrices the fast path refuses.
inline SymmetricEigen3 symmetric_eigen3_double(const Eigen::Matrix3f& a) {
  SymmetricEigen3 out;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(a.cast<double>());
  out.values = es.eigenvalues().cwiseMax(0.0).cast<float>();
  out.smallest = es.eigenvectors().col(0).cast<float>();
  out.largest = es.eigenvectors().col(2).cast<float>();
  return out;
}

/// A block of matrices in structure-of-arrays form, for the fast path over all of them at once:
/// one matrix per lane, so the compiler runs the lanes in SIMD registers. The normal estimation
/// fills one block with the covariances of kSize points at a time.
struct Eigen3Block {
  static constexpr int kSize = 16;
  float a00[kSize], a01[kSize], a02[kSize], a11[kSize], a12[kSize], a22[kSize];  ///< in
  float l0[kSize], l1[kSize], l2[kSize];                                           ///< ascending
  float sx[kSize], sy[kSize], sz[kSize];                                           ///< of l0
  float gx[kSize], gy[kSize], gz[kSize];                                           ///< of l2 (if asked for)
  std::int32_t ok[kSize];  ///< 0: use symmetric_eigen3_double for that lane (int, not bool: a lane of the floats' width)
};

/// symmetric_eigen3_fast on every lane of the block (the same arithmetic, so the same results), in
/// the widest vector lanes the processor has (symmetric_eigen3.cpp, vector_clones.hpp).
void symmetric_eigen3_block(Eigen3Block& b, bool want_largest);

/// The decomposition, by the fast path where it is well conditioned, else by Eigen in double.
inline SymmetricEigen3 symmetric_eigen3(const Eigen::Matrix3f& a, bool want_largest) {
  SymmetricEigen3 out;
  if (symmetric_eigen3_fast(a, want_largest, out)) return out;
  return symmetric_eigen3_double(a);
}

}  // namespace trussseg::detail
