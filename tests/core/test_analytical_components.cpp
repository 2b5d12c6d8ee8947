// The improved mode's clutter filter (AnalyticalConfig::component_filter) in simulated scans: it
// drops the trees' returns (trunk faces under broad canopy facets) and keeps a lattice seen from
// inside, whose nearest nodes fill more returns than all its bars further out. It compares the
// surface its kinds of region cover, not their returns. Validation seeds (100, 104); the scan of
// the space frame is one where counting returns dropped nearly all of the structure (issue #35).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <unistd.h>

#include "trussseg/io/pcd.hpp"
#include "trussseg/seg/analytical.hpp"
#include "trussseg/sim/dataset.hpp"

using namespace trussseg;
namespace fs = std::filesystem;

namespace {

struct Counts {
  std::size_t tp = 0, fp = 0, structure = 0;
};

/// improved with and without the filter on scans first..count-1 of a simulated world.
std::array<Counts, 2> score_world(const std::string& scene, const std::string& sensor, std::uint64_t seed,
                                  std::size_t first, std::size_t count) {
  const fs::path dir = fs::temp_directory_path() / ("trussseg-components-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  DatasetOptions o;
  o.scene = load_scene_spec(scene);
  o.sensor = load_sensor_model(sensor);
  o.seed = seed;
  o.count = count;
  generate_dataset(o, dir);
  AnalyticalConfig with = analytical_config_for_mode("improved"), without = with;
  EXPECT_TRUE(with.component_filter);
  without.component_filter = false;
  std::array<Counts, 2> c;
  for (std::size_t i = first; i < count; ++i) {
    const PointCloud cloud = read_pcd(dir / scan_file_name(i));
    const auto labels = cloud.scalar("label");
    for (int k = 0; k < 2; ++k) {
      const AnalyticalResult r = AnalyticalSegmenter(k == 0 ? with : without).segment(cloud.positions(), int(cloud.width), int(cloud.height));
      for (std::size_t j = 0; j < r.pred.size(); ++j) {
        c[k].tp += r.pred[j] && labels[j] > 0;
        c[k].fp += r.pred[j] && labels[j] == 0;
        c[k].structure += labels[j] > 0;
      }
    }
  }
  fs::remove_all(dir);
  return c;
}

}  // namespace

TEST(AnalyticalComponents, TreesAreDroppedBarsKept) {
  const auto [with, without] = score_world("ortho-test", "os1-128", 100, 0, 4);
  EXPECT_LT(2 * with.fp, without.fp) << "false positives with the filter " << with.fp << ", without " << without.fp;
  EXPECT_GE(double(with.tp), 0.99 * double(without.tp));
}

TEST(AnalyticalComponents, ALatticeAroundTheSensorIsKept) {
  const auto [with, without] = score_world("family-5003", "os1-128-ideal", 104, 6, 7);
  ASSERT_GT(without.tp, without.structure / 2) << "the scan's structure is found without the filter";
  EXPECT_GE(double(with.tp), 0.95 * double(without.tp)) << with.tp << " of " << without.tp << " structure returns kept";
}
