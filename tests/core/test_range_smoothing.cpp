// Range smoothing against constructed range images: a noisy wall (the noise falls, the wall stays
// where it is), a noise-free slanted plane (symmetric pairs leave it in place), a plate in front of
// a wall (no point is pulled across the step), a bar corner seen edge-on (the corner stays sharp),
// and excluded or missing pixels (never moved, never averaged in).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "trussseg/core/error.hpp"
#include "trussseg/seg/range_smoothing.hpp"

using namespace trussseg;

namespace {

constexpr int kW = 60, kH = 40;
constexpr float kDeg = 3.14159265f / 180.0f;

/// Direction of pixel (row, col): an OS1-128-like grid of 0.35 deg rows and 0.7 deg columns around +x.
Eigen::Vector3f direction(int row, int col) {
  const float el = float(row - kH / 2) * 0.35f * kDeg, az = float(col - kW / 2) * 0.7f * kDeg;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

/// Range along unit `d` to the plane n . x = offset.
float to_plane(const Eigen::Vector3f& d, const Eigen::Vector3f& n, float offset) { return offset / n.dot(d); }

/// Distance of p to the plane n . x = offset (n unit).
float off_plane(const Eigen::Vector3f& p, const Eigen::Vector3f& n, float offset) { return std::abs(n.dot(p) - offset); }

}  // namespace

TEST(RangeSmoothing, NoisyWallGetsQuieterAndStaysInPlace) {
  // Wall x = 4 m, Gaussian range noise of 1.5 cm (the OS1-128 model within 8.8 m).
  const Eigen::Vector3f n = Eigen::Vector3f::UnitX();
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.015f);
  std::vector<Eigen::Vector3f> pts;
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) {
      const Eigen::Vector3f d = direction(r, c);
      pts.push_back((to_plane(d, n, 4.0f) + noise(rng)) * d);
    }
  RangeSmoothingConfig cfg;
  cfg.window = 2;
  cfg.tolerance = 0.1f;  // wide: every pair of the wall joins, so the noise falls by about sqrt(25)
  const auto out = smooth_ranges(pts, kW, kH, {}, cfg);
  double raw2 = 0, smooth2 = 0, bias = 0;
  int inner = 0;
  for (int r = 2; r < kH - 2; ++r)
    for (int c = 2; c < kW - 2; ++c) {
      const std::size_t i = std::size_t(r) * kW + std::size_t(c);
      raw2 += std::pow(pts[i].x() - 4.0f, 2);
      smooth2 += std::pow(out[i].x() - 4.0f, 2);
      bias += out[i].x() - 4.0f;
      ++inner;
      // Along its own ray: the direction does not change.
      EXPECT_LT((out[i].normalized() - pts[i].normalized()).norm(), 1e-5f) << r << "," << c;
    }
  // Every second row only: those rows as before (all rows still serve as pair members), the others
  // as measured.
  const auto even = smooth_ranges(pts, kW, kH, {}, cfg, 2);
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(even[i], (i / kW) % 2 == 0 ? out[i] : pts[i]) << i;
  EXPECT_THROW(smooth_ranges(pts, kW, kH, {}, cfg, 0), InputError);
  const double raw_rms = std::sqrt(raw2 / inner), smooth_rms = std::sqrt(smooth2 / inner);
  EXPECT_NEAR(raw_rms, 0.015, 0.002);
  EXPECT_LT(smooth_rms, 0.3 * raw_rms);  // sqrt(1/25) = 0.2 for independent noise
  EXPECT_LT(std::abs(bias / inner), 0.002);
}

TEST(RangeSmoothing, NoiseFreeSlantedPlaneStaysOnThePlane) {
  // A plane at 50 deg to the view, like a bar's side face or the ground seen obliquely: the mean
  // of a symmetric pair equals the centre's range to first order. The second-order term (range on
  // a plane is 1 / cos of the angle to its normal, so it curves in the image) is half the pair's
  // second difference, r (1 + 2 tan^2) dtheta^2 / 2 per pixel of offset squared: about 3 mm at
  // the image's most oblique corner for pairs 2 pixels out, a fifth of the 1.5 cm noise.
  const Eigen::Vector3f n = Eigen::Vector3f(std::cos(50 * kDeg), std::sin(50 * kDeg), 0.2f).normalized();
  std::vector<Eigen::Vector3f> pts;
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) {
      const Eigen::Vector3f d = direction(r, c);
      pts.push_back(to_plane(d, n, 3.0f) * d);
    }
  RangeSmoothingConfig cfg;
  cfg.window = 2;
  cfg.tolerance = 0.025f;
  const auto out = smooth_ranges(pts, kW, kH, {}, cfg);
  float worst = 0;
  for (const auto& p : out) worst = std::max(worst, off_plane(p, n, 3.0f));
  EXPECT_LT(worst, 4e-3f);
  EXPECT_GT(worst, 0.0f);  // the test sees the curvature it bounds
}

TEST(RangeSmoothing, StepEdgesAndCornersStaySharp) {
  // Plate x = 3 m over columns < 30, wall x = 3.3 m beyond (a 30 cm step: no pair across it joins);
  // rows >= 30 instead see a bar corner edge-on: two faces at +-45 deg meeting at column 45, whose
  // second difference at the corner (2 x 0.7 deg x 3 m x tan 45 deg ~ 7 cm) is above the tolerance.
  const Eigen::Vector3f plate_n = Eigen::Vector3f::UnitX();
  const Eigen::Vector3f left_n = Eigen::Vector3f(1, 1, 0).normalized(), right_n = Eigen::Vector3f(1, -1, 0).normalized();
  const Eigen::Vector3f corner = direction(30, 45) * 3.0f;  // the corner's edge passes here, along z
  const float left_off = left_n.dot(corner), right_off = right_n.dot(corner);
  std::vector<Eigen::Vector3f> pts;
  std::vector<int> surface;  // 0 plate, 1 wall, 2 left face, 3 right face
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) {
      const Eigen::Vector3f d = direction(r, c);
      if (r < 30) {
        const bool plate = c < 30;
        pts.push_back(to_plane(d, plate_n, plate ? 3.0f : 3.3f) * d);
        surface.push_back(plate ? 0 : 1);
      } else {
        // The nearer of the two faces' planes along the ray is the surface seen (a convex corner).
        const float a = to_plane(d, left_n, left_off), b = to_plane(d, right_n, right_off);
        pts.push_back(std::min(a, b) * d);
        surface.push_back(a < b ? 2 : 3);
      }
    }
  RangeSmoothingConfig cfg;
  cfg.window = 2;
  cfg.tolerance = 0.025f;
  const auto out = smooth_ranges(pts, kW, kH, {}, cfg);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const int s = surface[i];
    const float off = s == 0 ? off_plane(out[i], plate_n, 3.0f)
                      : s == 1 ? off_plane(out[i], plate_n, 3.3f)
                      : s == 2 ? off_plane(out[i], left_n, left_off)
                               : off_plane(out[i], right_n, right_off);
    EXPECT_LT(off, 2e-3f) << "pixel " << i / kW << "," << i % kW << " surface " << s;
  }
}

TEST(RangeSmoothing, ExcludedAndMissingPixelsNeitherMoveNorCount) {
  const Eigen::Vector3f n = Eigen::Vector3f::UnitX();
  std::vector<Eigen::Vector3f> pts;
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) {
      const Eigen::Vector3f d = direction(r, c);
      pts.push_back(to_plane(d, n, 4.0f) * d);
    }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::size_t hole = 10 * kW + 10, odd = 20 * kW + 20;
  pts[hole] = Eigen::Vector3f::Constant(nan);
  // An excluded pixel 1 cm off the wall (within the tolerance): averaged in, it would pull its
  // neighbours; excluded, it stays where it is and they stay on the wall.
  pts[odd] *= 1.0f + 0.01f / pts[odd].norm();
  std::vector<std::uint8_t> excluded(pts.size(), 0);
  excluded[odd] = 1;
  RangeSmoothingConfig cfg;
  cfg.window = 1;
  cfg.tolerance = 0.05f;
  const auto out = smooth_ranges(pts, kW, kH, excluded, cfg);
  EXPECT_TRUE(std::isnan(out[hole].x()));
  EXPECT_EQ(out[odd], pts[odd]);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (i != hole && i != odd) EXPECT_LT(off_plane(out[i], n, 4.0f), 5e-4f) << i;  // second order, as above
  // Off: a copy.
  cfg.window = 0;
  const auto same = smooth_ranges(pts, kW, kH, excluded, cfg);
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (i != hole) EXPECT_EQ(same[i], pts[i]);
  // Bad shapes are input errors.
  EXPECT_THROW(smooth_ranges(pts, kW + 1, kH, {}, {}), InputError);
  EXPECT_THROW(smooth_ranges(pts, kW, kH, std::vector<std::uint8_t>(3, 0), {}), InputError);
  cfg.window = 9;
  EXPECT_THROW(smooth_ranges(pts, kW, kH, {}, cfg), InputError);
}
