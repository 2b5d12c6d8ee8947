#pragma once
// Mixed-pixel (veil point) detection on an organized range image.
//
// A LiDAR beam has a footprint; where it straddles a depth discontinuity (a bar's edge in front of
// the ground or another bar) a real sensor returns a range between the two surfaces (Hebert and
// Krotkov 1992; docs/results/sensor.md). Such a point floats in the air, on neither surface: the segmenter
// should neither grow regions through it nor call it structure. The footprint is much smaller than
// the pixel spacing (13 mm against 61 mm per column at 5 m on an OS1-128), so a mixed pixel is a
// single sample on a step edge: along a row or a column of the range image its range lies strictly
// between its two neighbours', both steps are well above the range noise, and at least one side
// continues flat (the surface the step leaves). The last condition keeps a slanted surface (the
// ground seen at grazing incidence climbs by similar steps at every pixel) out.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace trussseg {

struct MixedPixelConfig {
  /// Each of the two range steps around a mixed pixel exceeds min_step + range_step x range (m).
  /// The sensor's 1-sigma precision is 1-3 cm within 14 m (docs/results/sensor.md) and a blended return
  /// that is not mixed lies within 3 cm of a surface: 8 cm leaves the noise out.
  float min_step = 0.08f;
  /// Growth of the step threshold with range (m per m): precision worsens with range.
  float range_step = 0.005f;
  /// A side is flat where the next step outward is below flat_ratio x the step at the pixel (or
  /// that neighbour has no return or lies outside the image): the pixel ends a step, not a ramp.
  float flat_ratio = 0.5f;
  /// The two neighbours lie at most this far apart in range (m): echoes of surfaces farther apart
  /// do not overlap in one pulse and the sensor returns one of them, not a blend (0.5 m for the
  /// OS1-128 model, plus noise).
  float max_gap = 0.6f;

  bool operator==(const MixedPixelConfig&) const = default;
};

/// 1 for every pixel of the width x height row-major range image (ranges measured from the origin,
/// the sensor of a scan in its own frame) that is a mixed pixel along its row or its column; 0
/// otherwise and for no-return (non-finite) points. Linear in the pixels. Columns do not wrap
/// around (the image need not span 360 deg). points.size() must equal width x height (InputError).
std::vector<std::uint8_t> find_mixed_pixels(std::span<const Eigen::Vector3f> points, int width, int height,
                                            const MixedPixelConfig& config = {});

}  // namespace trussseg
