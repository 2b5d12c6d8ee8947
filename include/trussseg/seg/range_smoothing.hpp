#pragma once
// Edge-preserving smoothing of an organized scan's ranges along the beams.
//
// A real sensor's range noise (1.5 cm within 8.8 m on the OS1-128 model, docs/results/sensor.md) is
// large against the few centimetres a close bar face's neighbourhood spans, so PCA normals there
// scatter beyond the region-growing angle and the bar's points join no region
// (docs/results/mixed-pixels.md). Each point is moved along its own ray to the mean range of itself and
// the symmetric pairs of window pixels (opposite offsets) that continue a locally linear surface
// through it: |r(a) + r(b) - 2 r| within the tolerance. The mean of a symmetric pair equals the
// centre's range to first order on any smooth surface (slanted ground included), so a plane stays
// where it is (to a few millimetres at oblique incidence: the second-order term) while the noise
// falls by up to sqrt(pairs x 2 + 1); at a depth step (a bar's edge in front of the background)
// the pair fails the test and the edge stays sharp. Only the range
// changes: the point keeps its pixel, its ray and its index.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace trussseg {

struct RangeSmoothingConfig {
  /// The largest window accepted (a 17 x 17 window's 144 pairs: far beyond any bar face).
  static constexpr int kMaxWindow = 8;
  /// Half-size of the pixel window whose symmetric pairs are averaged (2: the 5 x 5 window's
  /// twelve pairs; 0: off; at most kMaxWindow).
  int window = 2;
  /// A pair joins the mean when its second difference |r(a) + r(b) - 2 r| is below tolerance +
  /// range_tolerance x r (m). Noise of sigma gives a second difference of sigma x sqrt(6) (3.7 cm
  /// for the OS1-128's 1.5 cm), so 2.5 cm keeps the quieter pairs only; looser values let the
  /// pairs that straddle a bar's corner (a few centimetres of second difference at close range)
  /// round it, and region growing then joins the faces of a bar (docs/results/mixed-pixels.md). A depth
  /// step (a bar's edge in front of the background) is far above it.
  float tolerance = 0.025f;
  float range_tolerance = 0.0f;  ///< see tolerance (m per m)

  bool operator==(const RangeSmoothingConfig&) const = default;
};

/// The points of the width x height row-major range image (sensor at the origin) with smoothed
/// ranges. Points with excluded[i] != 0 (empty: none) and no-return (non-finite) points neither
/// move nor serve as pair members; they are copied as they are. Columns do not wrap around.
/// Only rows 0, row_step, 2 row_step, ... are smoothed (the rows a caller that segments every
/// row_step-th row reads; all rows still serve as pair members); the others are copied as well.
/// Linear in the pixels. points.size() must equal width x height, excluded be empty or of that
/// size, and row_step >= 1 (InputError).
std::vector<Eigen::Vector3f> smooth_ranges(std::span<const Eigen::Vector3f> points, int width, int height,
                                           std::span<const std::uint8_t> excluded,
                                           const RangeSmoothingConfig& config = {}, int row_step = 1);

}  // namespace trussseg
