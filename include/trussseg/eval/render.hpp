#pragma once
// Pictures of labelled or segmented clouds: points splatted as small shaded discs with a z-buffer.
#include <Eigen/Core>
#include <string>

#include "trussseg/core/point_cloud.hpp"
#include "trussseg/io/png.hpp"

namespace trussseg {

enum class RenderColor {
  Label,      ///< ground truth: structure (label > 0) orange, background grey-green
  Pred,       ///< prediction (pred > 0 = structure), same palette
  Confusion,  ///< needs both fields: TP green, FP red, FN blue, TN grey
  Height,     ///< height along the up axis through a blue-green-yellow-red ramp
  Instance,   ///< one colour per value of instance_field (>= 0; a face or bar id), background grey-green
};
enum class RenderView {
  Perspective,  ///< oblique, 30 deg above the horizon, looking at the median point
  Top,          ///< orthographic, looking down the up axis
  Side,         ///< orthographic, looking horizontally
};

struct RenderOptions {
  RenderColor color = RenderColor::Label;
  RenderView view = RenderView::Perspective;
  int width = 1280;   ///< image size in pixels
  int height = 960;
  std::string label_field = "label";
  std::string pred_field = "pred";
  std::string instance_field = "face";  ///< for RenderColor::Instance
  /// Disc radius in pixels. 1.5 (a 3-pixel disc) closes the gaps between neighbouring returns of
  /// a 512-step scan at the default size without smearing thin bars.
  float point_radius_px = 1.5f;
  /// "Up" in the cloud's frame. Zero = estimate: the normal of the cloud's dominant plane (the
  /// terrain; the background points' plane when a label field exists), pointing to the side the
  /// structure and trees stand on. Scans are stored in the sensor frame at a random orientation,
  /// so the cloud's own z is usually not up.
  Eigen::Vector3f up = Eigen::Vector3f::Zero();
};

/// Throws InputError if the cloud has no finite point or lacks the fields the colour mode needs.
RgbImage render_cloud(const PointCloud& cloud, const RenderOptions& options);

/// What annotate_render() writes on a picture.
struct RenderAnnotation {
  std::string title;  ///< first line, top left (the CLI: the cloud's file name)
};

/// Draws on a picture render_cloud() made of `cloud` with `options`: a frame round the view, the
/// title, a line of the cloud's numbers (points; with both the label and the prediction field,
/// IoU, precision, recall and F1 of the structure class, as `evaluate` computes them) and a
/// legend of the colour mode's colours, each on a white box, in a bitmap font scaled with the
/// image. Text is upper case; characters outside the font are drawn as '?'.
void annotate_render(RgbImage& image, const PointCloud& cloud, const RenderOptions& options,
                     const RenderAnnotation& annotation);

/// "label" | "pred" | "confusion" | "height" | "instance"; throws InputError naming `what`.
RenderColor parse_render_color(const std::string& name, const std::string& what = "--color");
/// "perspective" | "top" | "side"; throws InputError naming `what`.
RenderView parse_render_view(const std::string& name, const std::string& what = "--view");
/// "auto" (zero vector) | "x" | "y" | "z" | "-x" | "-y" | "-z"; throws InputError naming `what`.
Eigen::Vector3f parse_up_axis(const std::string& name, const std::string& what = "--up");

/// The estimated up axis (see RenderOptions::up); exposed for tests.
Eigen::Vector3f estimate_up(const PointCloud& cloud, const std::string& label_field = "label");

}  // namespace trussseg
