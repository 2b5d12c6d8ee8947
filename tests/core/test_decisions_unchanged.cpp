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
  const char* sensor;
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
      // authors' implementation (docs/results/peer-rs-seg.md); improved's rows were recomputed once when
      // improved was re-tuned on purpose for the realistic sensor (docs/results/mixed-pixels.md). The
      // realistic sensor's rows were added with the range smoothing of improved's normals, whose
      // decisions on these two clean scans are those of the build before it.
      {"os1-128-ideal", true, "improved", 0, 33941, 10492005436712990770ull},
      {"os1-128-ideal", true, "hybrid", 1, 20630, 12763575511554044765ull},
      {"os1-128-ideal", false, "improved", 0, 33985, 6427142530655237628ull},
      {"os1-128-ideal", false, "hybrid", 1, 22951, 77291248717630370ull},
      {"os1-128", true, "improved", 0, 35658, 12092858700970091249ull},
      {"os1-128", true, "improved", 1, 35189, 4787582083012595326ull},
      {"os1-128", true, "hybrid", 1, 21098, 9219922560113731647ull},
  };
  // TRUSSSEG_PRINT_DECISIONS=1 prints the numbers instead of checking them (how they were made).
  const bool print_only = std::getenv("TRUSSSEG_PRINT_DECISIONS") != nullptr;
  for (const std::string sensor : {"os1-128-ideal", "os1-128"})
  for (bool organized : {true, false}) {
    if (sensor == "os1-128" && !organized) continue;
    DatasetOptions o;
    o.scene = load_scene_spec("ortho-test");
    // The clean model is byte-identical to the sensor the first numbers were computed on.
    o.sensor = load_sensor_model(sensor);
    o.seed = 100;
    o.count = 2;
    o.organized = organized;
    const fs::path sub = dir / sensor / (organized ? "organized" : "unorganized");
    generate_dataset(o, sub);
    for (const Case& c : cases) {
      if (c.organized != organized || sensor != c.sensor) continue;
      const PointCloud cloud = read_pcd(sub / scan_file_name(c.index));
      const AnalyticalSegmenter seg(analytical_config_for_mode(c.mode));
      const AnalyticalResult r = seg.segment(cloud.positions(), int(cloud.width), int(cloud.height));
      const Decisions d = decisions_of(r.pred);
      if (print_only) {
        std::printf("{\"%s\", %s, \"%s\", %zu, %zu, %lluull},\n", c.sensor, organized ? "true" : "false", c.mode, c.index, d.structure,
                    (unsigned long long)d.hash);
        continue;
      }
      SCOPED_TRACE(sensor + " " + c.mode + (organized ? " organized" : " unorganized"));
      EXPECT_EQ(d.structure, c.structure);
      EXPECT_EQ(d.hash, c.hash);
    }
  }
  fs::remove_all(dir);
}
