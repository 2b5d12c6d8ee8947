// The analytical method's decisions on simulated ortho-test scans, organized (range-image
// neighbourhoods) and unorganized (k-d tree), against numbers computed once with the build before
// the duplicate-point guards of the neighbourhood searches and the density filter (a count and an
// FNV-1a hash of the per-point decisions). Those guards must only bound the work on degenerate
// clouds; on real scans every decision stays. Validation seed 100; nothing is tuned here.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "trussseg/io/pcd.hpp"
#include "trussseg/seg/analytical.hpp"
#include "trussseg/sim/dataset.hpp"

using namespace trussseg;
namespace fs = std::filesystem;

namespace {

struct Decisions {
  std::size_t structure = 0;
  std::uint64_t hash = 1469598103934665603ull;
};

Decisions decisions_of(const std::vector<std::uint8_t>& pred) {
  Decisions d;
  for (std::uint8_t v : pred) {
    d.structure += v != 0;
    d.hash = (d.hash ^ std::uint64_t(v != 0)) * 1099511628211ull;
  }
  return d;
}

struct Case {
  bool organized;
  const char* mode;
  std::size_t index;
  std::size_t structure;
  std::uint64_t hash;
};

}  // namespace

TEST(DecisionsUnchanged, SimulatedOrthoTestScans) {
  const fs::path dir = fs::temp_directory_path() / ("trussseg-decisions-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Case cases[] = {
      // hybrid's rows were recomputed once when the paper presets changed on purpose to follow the
      // authors' implementation (docs/peer-rs-seg.md); improved's rows were recomputed once when
      // improved was re-tuned on purpose for the realistic sensor (docs/mixed-pixels.md).
      {true, "improved", 0, 33941, 10492005436712990770ull},
      {true, "hybrid", 1, 20630, 12763575511554044765ull},
      {false, "improved", 0, 33985, 6427142530655237628ull},
      {false, "hybrid", 1, 22951, 77291248717630370ull},
  };
  // TRUSSSEG_PRINT_DECISIONS=1 prints the numbers instead of checking them (how they were made).
  const bool print_only = std::getenv("TRUSSSEG_PRINT_DECISIONS") != nullptr;
  for (bool organized : {true, false}) {
    DatasetOptions o;
    o.scene = load_scene_spec("ortho-test");
    o.sensor = load_sensor_model("os1-128-ideal");  // the clean model, byte-identical to the sensor these numbers were computed on
    o.seed = 100;
    o.count = 2;
    o.organized = organized;
    const fs::path sub = dir / (organized ? "organized" : "unorganized");
    generate_dataset(o, sub);
    for (const Case& c : cases) {
      if (c.organized != organized) continue;
      const PointCloud cloud = read_pcd(sub / scan_file_name(c.index));
      const AnalyticalSegmenter seg(analytical_config_for_mode(c.mode));
      const AnalyticalResult r = seg.segment(cloud.positions(), int(cloud.width), int(cloud.height));
      const Decisions d = decisions_of(r.pred);
      if (print_only) {
        std::printf("{%s, \"%s\", %zu, %zu, %lluull},\n", organized ? "true" : "false", c.mode, c.index, d.structure,
                    (unsigned long long)d.hash);
        continue;
      }
      SCOPED_TRACE(std::string(c.mode) + (organized ? " organized" : " unorganized"));
      EXPECT_EQ(d.structure, c.structure);
      EXPECT_EQ(d.hash, c.hash);
    }
  }
  fs::remove_all(dir);
}
