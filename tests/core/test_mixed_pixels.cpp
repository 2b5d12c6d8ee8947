// Mixed-pixel detection against constructed range images: a plate in front of a wall with blended
// returns (veil points) along its edges, a bar one pixel wide, a ramp (the ground at a slant), and a
// plate far in front of a wall (no blend: echoes too far apart).
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <functional>
#include <limits>
#include <random>

#include "trussseg/core/error.hpp"
#include "trussseg/seg/mixed_pixels.hpp"

using namespace trussseg;

namespace {

constexpr int kW = 60, kH = 40;
constexpr float kDeg = 3.14159265f / 180.0f;

/// Direction of pixel (row, col): an OS1-128-like grid of 0.35 deg rows and 0.7 deg columns around +x.
Eigen::Vector3f direction(int row, int col, float el0 = 0) {
  const float el = el0 + float(row - kH / 2) * 0.35f * kDeg, az = float(col - kW / 2) * 0.7f * kDeg;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

/// Range along `d` to the plane x = depth.
float to_plane_x(const Eigen::Vector3f& d, float depth) { return depth / d.x(); }

/// A kW x kH image from range(row, col) (NaN = no return), with uniform noise of +-1 cm.
std::vector<Eigen::Vector3f> image(const std::function<float(int, int, const Eigen::Vector3f&)>& range, float el0 = 0) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> noise(-0.01f, 0.01f);
  std::vector<Eigen::Vector3f> pts;
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) {
      const Eigen::Vector3f d = direction(r, c, el0);
      pts.push_back((range(r, c, d) + noise(rng)) * d);
    }
  return pts;
}

}  // namespace

TEST(MixedPixels, VeilAlongThePlateEdgesOnly) {
  // Plate x = 5 m over rows < 20 and columns < 30, wall x = 5.3 m elsewhere. The pixels just past
  // its right edge (column 30) and just above its top edge (row 20) are blended returns halfway
  // between plate and wall; the corner pixel (20, 30) sees the wall. A bar one pixel wide at
  // x = 4.5 m stands before the wall in column 45.
  auto plate_wall = [](int r, int c, const Eigen::Vector3f& d) {
    const float plate = to_plane_x(d, 5.0f), wall = to_plane_x(d, 5.3f);
    if (c == 45) return to_plane_x(d, 4.5f);
    if (r < 20 && c < 30) return plate;
    if ((c == 30 && r < 20) || (r == 20 && c < 30)) return 0.5f * (plate + wall);
    return wall;
  };
  const auto pts = image(plate_wall);
  const auto mixed = find_mixed_pixels(pts, kW, kH);
  ASSERT_EQ(mixed.size(), pts.size());
  int found = 0;
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) {
      const bool veil = (c == 30 && r < 20) || (r == 20 && c < 30);
      // Border pixels lack the second neighbour on one side; a veil pixel there still has a flat
      // side. All veil pixels here lie inside the image.
      EXPECT_EQ(mixed[std::size_t(r * kW + c)], veil ? 1 : 0) << "row " << r << " col " << c;
      found += mixed[std::size_t(r * kW + c)];
    }
  EXPECT_EQ(found, 20 + 30);
}

TEST(MixedPixels, RampAndDistantSurfacesAreNotMixed) {
  // The ground z = -1.5 m seen 6.4-20 deg down: each row's range steps by 0.07-0.75 m, every
  // step about as large as the next, so no pixel ends a step.
  const auto ground = image([](int, int, const Eigen::Vector3f& d) { return -1.5f / d.z(); }, -13.0f * kDeg);
  for (std::size_t i = 0; i < ground.size(); ++i) ASSERT_TRUE(ground[i].allFinite());
  const auto m1 = find_mixed_pixels(ground, kW, kH);
  EXPECT_EQ(std::count(m1.begin(), m1.end(), 1), 0);
  // A plate at 5 m and a wall at 8 m with a return halfway in column 30: 3 m apart, more than
  // max_gap (their echoes are separate), so not flagged; with max_gap 4 m it is, in all 40 rows.
  auto far_wall = [](int, int c, const Eigen::Vector3f& d) {
    const float plate = to_plane_x(d, 5.0f), wall = to_plane_x(d, 8.0f);
    return c < 30 ? plate : c == 30 ? 0.5f * (plate + wall) : wall;
  };
  const auto pts = image(far_wall);
  const auto m2 = find_mixed_pixels(pts, kW, kH);
  EXPECT_EQ(std::count(m2.begin(), m2.end(), 1), 0);
  MixedPixelConfig wide;
  wide.max_gap = 4.0f;
  const auto m3 = find_mixed_pixels(pts, kW, kH, wide);
  EXPECT_EQ(std::count(m3.begin(), m3.end(), 1), kH);
  for (int r = 0; r < kH; ++r) EXPECT_EQ(m3[std::size_t(r * kW + 30)], 1);
}

TEST(MixedPixels, NoReturnsAndBadLayout) {
  // A no-return pixel is never mixed and makes no step for its neighbours.
  auto holes = [](int, int c, const Eigen::Vector3f& d) {
    if (c == 30) return std::numeric_limits<float>::quiet_NaN();
    return to_plane_x(d, c < 30 ? 5.0f : 5.3f);
  };
  const auto pts = image(holes);
  const auto m = find_mixed_pixels(pts, kW, kH);
  EXPECT_EQ(std::count(m.begin(), m.end(), 1), 0);
  EXPECT_THROW(find_mixed_pixels(pts, kW + 1, kH), InputError);
}
