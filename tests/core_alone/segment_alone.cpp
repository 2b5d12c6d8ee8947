// Links trussseg::core and nothing else of the project (no file formats, YAML, JSON or Embree):
// what a Python module or a ROS node gets to segment a scan. Segments a known scene, a ground
// plane with a 2 m vertical bar, and checks the outcome from the geometry; exit 0 on success.
#include <Eigen/Core>
#include <cstdio>
#include <vector>

#include "trussseg/eval/metrics.hpp"
#include "trussseg/seg/analytical.hpp"

int main() {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::int8_t> truth;
  // Ground z = 0 on a 6 x 6 m grid every 5 cm.
  for (int i = -60; i <= 60; ++i)
    for (int j = -60; j <= 60; ++j) points.emplace_back(0.05f * i, 0.05f * j, 0.0f), truth.push_back(0);
  // A 0.1 m square bar from z = 0.05 to 2 m at (1, 1), its four faces sampled every 2 cm.
  for (int k = 0; k < 98; ++k)
    for (int s = 0; s < 5; ++s) {
      const float z = 0.05f + 0.02f * float(k), t = -0.05f + 0.025f * float(s);
      for (const Eigen::Vector2f& xy : {Eigen::Vector2f(-0.05f, t), Eigen::Vector2f(0.05f, t), Eigen::Vector2f(t, -0.05f),
                                        Eigen::Vector2f(t, 0.05f)})
        points.emplace_back(1.0f + xy.x(), 1.0f + xy.y(), z), truth.push_back(1);
    }
  const trussseg::AnalyticalSegmenter segmenter(trussseg::analytical_config_for_mode("hybrid"));
  const trussseg::AnalyticalResult r = segmenter.segment(points);
  const trussseg::Metrics m = trussseg::metrics(trussseg::confusion(truth, r.pred));
  // The support plane is z = 0; the bar above the slab is structure, the ground is not (but for a
  // few points at the bar's foot, which the fine step may join to the bar's lowest region).
  const bool plane = r.plane_found && std::abs(r.plane.z()) > 0.99f && std::abs(r.plane[3]) < 0.05f;
  std::size_t above = 0, above_found = 0, ground_called = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (truth[i] == 1 && points[i].z() > segmenter.config().ransac.distance_threshold + 0.1f) ++above, above_found += r.pred[i];
    if (truth[i] == 0) ground_called += r.pred[i];
  }
  std::printf("plane %d (%.3f %.3f %.3f %.3f), bar above the slab %zu/%zu, ground called structure %zu, IoU %.3f\n",
              int(plane), r.plane[0], r.plane[1], r.plane[2], r.plane[3], above_found, above, ground_called, m.iou);
  return plane && above_found == above && ground_called <= 10 && m.iou > 0.7 ? 0 : 1;
}
