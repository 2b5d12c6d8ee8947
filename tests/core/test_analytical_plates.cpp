// Plates (walkways, roofs: background by the structure family's label rule, truss.hpp) in simulated
// scans: the improved mode's interior-cell test (support_min_interior) calls them support, where
// the fill test alone took them for the coplanar faces of a lattice; the bars keep their points.
// Validation seed 100; the value itself was chosen on the validation family (issue #35).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <unistd.h>

#include "trussseg/io/pcd.hpp"
#include "trussseg/seg/analytical.hpp"
#include "trussseg/sim/dataset.hpp"

using namespace trussseg;
namespace fs = std::filesystem;

TEST(AnalyticalPlates, WalkwayAndRoofAreSupportNotBars) {
  const fs::path dir = fs::temp_directory_path() / ("trussseg-plates-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  DatasetOptions o;
  o.scene = load_scene_spec("ortho-test");
  TrussParams& p = *o.scene.structure;
  p.cells = {3, 3, 3};
  p.walkway_level = 1;
  p.roof = true;
  o.sensor = load_sensor_model("os1-128");
  o.seed = 100;
  o.count = 4;
  generate_dataset(o, dir);
  AnalyticalConfig with = analytical_config_for_mode("improved"), without = with;
  ASSERT_GT(with.support_min_interior, 0.0f);
  without.support_min_interior = 0;
  std::size_t fp[2] = {0, 0}, tp[2] = {0, 0}, bars = 0;
  for (std::size_t i = 0; i < o.count; ++i) {
    const PointCloud cloud = read_pcd(dir / scan_file_name(i));
    const auto labels = cloud.scalar("label");
    for (int k = 0; k < 2; ++k) {
      const AnalyticalSegmenter seg(k == 0 ? with : without);
      const AnalyticalResult r = seg.segment(cloud.positions(), int(cloud.width), int(cloud.height));
      for (std::size_t j = 0; j < r.pred.size(); ++j) {
        fp[k] += r.pred[j] && labels[j] == 0;
        tp[k] += r.pred[j] && labels[j] > 0;
        if (k == 0) bars += labels[j] > 0;
      }
    }
  }
  fs::remove_all(dir);
  // Without the test the plates are a large share of the false positives; with it most are gone,
  // and the bars lose (almost) nothing.
  EXPECT_GT(fp[1], 2 * fp[0]) << "fp with " << fp[0] << " without " << fp[1];
  EXPECT_GT(fp[1] - fp[0], bars / 20) << "plate points " << fp[1] - fp[0] << " of " << bars << " bar points";
  EXPECT_GE(double(tp[0]), 0.99 * double(tp[1]));
}
