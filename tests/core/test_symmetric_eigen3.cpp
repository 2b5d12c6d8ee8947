// The single-precision closed-form 3x3 eigen-solver of the normal estimation against Eigen's
// double-precision solver, on covariances shaped like the neighbourhoods it sees: planar patches
// (one tiny eigenvalue), bar-like lines (two tiny), isotropic blobs and exact repeats.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>

#include "../../src/seg/symmetric_eigen3.hpp"

namespace {

using trussseg::detail::symmetric_eigen3;

/// R diag(l) R^T for a random rotation R.
Eigen::Matrix3f covariance(const Eigen::Vector3f& l, std::mt19937& rng) {
  std::normal_distribution<float> g;
  const Eigen::Quaternionf q = Eigen::Quaternionf(g(rng), g(rng), g(rng), g(rng)).normalized();
  const Eigen::Matrix3f r = q.toRotationMatrix();
  return r * l.asDiagonal() * r.transpose();
}

void expect_matches_double(const Eigen::Matrix3f& a, float value_tol, float vector_tol) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ref(a.cast<double>());
  const Eigen::Vector3d lv = ref.eigenvalues();
  const auto got = symmetric_eigen3(a, true);
  const double scale = std::max(1e-30, lv.cwiseAbs().maxCoeff());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got.values[i] / scale, std::max(0.0, lv[i]) / scale, value_tol) << i;
  EXPECT_NEAR(got.smallest.norm(), 1.0f, 1e-4f);
  EXPECT_NEAR(got.largest.norm(), 1.0f, 1e-4f);
  // Eigenvectors up to sign; only where the eigenvalue is separated from the others.
  const double gap0 = (lv[1] - lv[0]) / scale, gap2 = (lv[2] - lv[1]) / scale;
  if (gap0 > 1e-3) {
    EXPECT_GT(std::abs(got.smallest.cast<double>().dot(ref.eigenvectors().col(0))), 1 - vector_tol);
  }
  if (gap2 > 1e-3) {
    EXPECT_GT(std::abs(got.largest.cast<double>().dot(ref.eigenvectors().col(2))), 1 - vector_tol);
  }
}

TEST(SymmetricEigen3, MatchesDoublePrecisionOnNeighbourhoodShapes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int trial = 0; trial < 2000; ++trial) {
    const float big = 1e-2f * (0.1f + u(rng));  // (10 cm)^2 spreads
    Eigen::Vector3f l;
    switch (trial % 4) {
      case 0: l = {big * 1e-3f * u(rng), big * (0.2f + u(rng)), big}; break;  // plane
      case 1: l = {big * 1e-4f * u(rng), big * 1e-3f * u(rng), big}; break;  // line
      case 2: l = {big * (0.5f + 0.5f * u(rng)), big * (0.5f + 0.5f * u(rng)), big}; break;  // blob
      default: l = {big * 1e-3f, big, big}; break;  // disc: two equal largest
    }
    expect_matches_double(covariance(l, rng), 5e-5f, 1e-5f);  // 1e-5 = 0.26 deg
  }
}

TEST(SymmetricEigen3, DegenerateMatricesFallBackWithoutNaN) {
  for (const Eigen::Matrix3f& a : {Eigen::Matrix3f(Eigen::Matrix3f::Zero()), Eigen::Matrix3f(Eigen::Matrix3f::Identity()),
                                   Eigen::Matrix3f(Eigen::Vector3f(0, 0, 1).asDiagonal()),
                                   Eigen::Matrix3f(Eigen::Vector3f(1, 1, 0).asDiagonal())}) {
    const auto got = symmetric_eigen3(a, true);
    EXPECT_TRUE(got.values.allFinite());
    EXPECT_TRUE(got.smallest.allFinite());
    EXPECT_TRUE(got.largest.allFinite());
    expect_matches_double(a, 1e-6f, 1e-5f);
  }
  // A diagonal plane: the normal is the axis of the zero eigenvalue.
  const auto plane = symmetric_eigen3(Eigen::Vector3f(2, 0, 1).asDiagonal(), true);
  EXPECT_NEAR(std::abs(plane.smallest.y()), 1.0f, 1e-6f);
  EXPECT_NEAR(std::abs(plane.largest.x()), 1.0f, 1e-6f);
}

}  // namespace
