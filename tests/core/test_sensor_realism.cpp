// Sensor realism against closed-form geometry: mixed pixels at a plate's edge, dropout rates per
// range band, intensity against incidence, motion during a sweep; presets and determinism.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <unistd.h>

#include "trussseg/core/error.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/sim/dataset.hpp"
#include "trussseg/sim/ray_caster.hpp"
#include "trussseg/sim/return_model.hpp"
#include "trussseg/sim/sensor.hpp"

using namespace trussseg;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;

// The rectangle x = x0, y in [y0, y1], z in [z0, z1], facing -x, one label.
TriangleMesh wall(float x0, float y0, float y1, float z0, float z1, std::uint32_t label) {
  TriangleMesh m;
  m.vertices = {{x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, {x0, y0, z1}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}};
  m.labels = {label, label};
  return m;
}

// One channel at elevation 0 looking along +x over a narrow fan; every effect off.
SensorModel fan(int steps, float fov_deg) {
  SensorModel s;
  s.name = "fan";
  s.vertical_angles_deg = {0.0f};
  s.horizontal_steps = steps;
  s.horizontal_fov_deg = fov_deg;
  s.min_range = 0.05f;
  s.max_range = 100.0f;
  s.range_noise_sigma = 0.0f;
  return s;
}

SensorModel with_footprint(SensorModel s) {
  s.footprint.divergence_deg = 0.18f;
  s.footprint.exit_diameter = 0.01f;
  s.footprint.rays = 5;
  s.footprint.surface_gap = 0.05f;
  s.footprint.blend_distance = 0.5f;
  s.footprint.label_tolerance = 0.03f;
  s.reflectivity.steel = s.reflectivity.terrain = 0.2f;  // the energies differ by geometry alone
  return s;
}

std::uint64_t fnv1a(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s.str()) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) : path(fs::temp_directory_path() / ("trussseg_realism_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

}  // namespace

// A steel plate (label 1) at 5 m with its edge at y = 0, in front of a wall (label 0). The ring
// sub-rays on +-u reach delta = exit/2 + 5 tan(0.09 deg) sideways at the plate, so a beam mixes
// exactly when its centre lies within delta of the edge. With the wall 0.3 m behind (< blend
// distance) the centre's surface carries 0.875 of the beam and the other 0.125: the return blends
// to 5 + 0.3 E_w / (E_p + E_w) or 5.3 - 0.3 E_p / (E_p + E_w) (E = weight / range^2), both more than
// 3 cm from either surface: background. With the wall 3 m behind nothing blends.
TEST(SensorRealism, MixedPixelsOnlyWithinTheFootprintOfAPlateEdge) {
  const int steps = 4000;
  const float fov = 4.0f;  // 0.001 deg per column
  const SensorModel s = with_footprint(fan(steps, fov));
  const double delta = 0.005 + 5.0 * std::tan(0.09 * kPi / 180.0);
  for (const float wall_x : {5.3f, 8.0f}) {
    TriangleMesh mesh = wall(5.0f, -5.0f, 0.0f, -1.0f, 1.0f, 1);
    mesh.append(wall(wall_x, -10.0f, 10.0f, -10.0f, 10.0f, 0));
    const RayCaster rc(mesh);
    Scan scan;
    rc.scan(s, Eigen::Isometry3f::Identity(), 1, scan);
    const double ep_near = 0.875 / 25.0, ew_near = 0.125 / (wall_x * wall_x);  // centre on the plate
    const double ep_far = 0.125 / 25.0, ew_far = 0.875 / (wall_x * wall_x);    // centre on the wall
    const double blend_near = 5.0 + (wall_x - 5.0) * ew_near / (ep_near + ew_near);
    const double blend_far = wall_x - (wall_x - 5.0) * ep_far / (ep_far + ew_far);
    int floating = 0, in_band = 0;
    for (int c = 0; c < steps; ++c) {
      const double az = s.azimuth_deg(c) * kPi / 180.0;
      const double yc = 5.0 * std::tan(az);  // the centre ray's crossing of the plate's plane
      const bool band = std::abs(yc) < delta;
      in_band += band;
      ASSERT_TRUE(scan.points[c].allFinite()) << c;
      const double x = scan.points[c].x();  // range x cos(azimuth): the depth along +x
      const bool on_plate = std::abs(x - 5.0) < 1e-3, on_wall = std::abs(x - wall_x) < 1e-3;
      if (on_plate) {
        EXPECT_EQ(scan.labels[c], 1u) << c;
      }
      if (on_wall) {
        EXPECT_EQ(scan.labels[c], 0u) << c;
      }
      if (on_plate || on_wall) {
        // Clean returns are the centre's surface, except where the beam's stronger part says otherwise
        // (never within a column of the footprint's edge is there doubt).
        if (std::abs(std::abs(yc) - delta) > 1e-4 && !band) {
          EXPECT_EQ(on_plate, yc < 0) << c;
        }
        if (wall_x < 5.5f) {
          EXPECT_FALSE(band && std::abs(std::abs(yc) - delta) > 1e-4) << "clean return in the band, column " << c;
        }
        continue;
      }
      ++floating;
      EXPECT_EQ(scan.labels[c], 0u) << c;
      EXPECT_LT(wall_x, 5.5f) << "a blend although the wall is beyond the blend distance, column " << c;
      EXPECT_LT(std::abs(yc), delta + 1e-4) << "mixed return outside the footprint, column " << c;
      EXPECT_NEAR(x, yc < 0 ? blend_near : blend_far, 1e-3) << c;
      EXPECT_GT(std::abs(x - 5.0), 0.03);
      EXPECT_GT(std::abs(x - wall_x), 0.03);
    }
    if (wall_x < 5.5f) {
      // Every beam within the footprint of the edge mixes: 2 delta / (5 m x 0.001 deg) columns.
      const double expected = 2.0 * std::atan(delta / 5.0) * 180.0 / kPi / (fov / steps);
      EXPECT_NEAR(in_band, expected, 2.0);
      EXPECT_NEAR(floating, expected, 3.0) << "fraction " << floating / expected;
    } else {
      EXPECT_EQ(floating, 0);
    }
  }
}

// A steel wall (reflectivity 0.2) at normal incidence at range D: the detection probability of the
// documented curve, p = 1 / (1 + exp((x - 1.25) / (0.25 / ln 9))) with x = sqrt(0.1 / s) / 40 and
// s = 0.2 cos(theta) / t^2, times 1 - random_loss, over 4 x 64 x 128 rays per range band.
TEST(SensorRealism, DropoutRatesPerRangeBandMatchTheConfiguredCurve) {
  SensorModel s = fan(128, 6.0f);
  s.vertical_angles_deg = uniform_vertical_angles(64, 6.0f);
  s.max_range = 200.0f;
  s.dropouts.enabled = true;
  s.dropouts.reference_reflectivity = 0.1f;
  s.dropouts.reference_range = 40.0f;
  s.dropouts.reference_probability = 0.9f;
  s.dropouts.width = 0.5f;
  s.dropouts.random_loss = 0.02f;
  s.reflectivity.steel = 0.2f;
  for (const double D : {20.0, 50.0, 40.0 * std::sqrt(2.0), 65.0, 75.0, 90.0}) {
    const RayCaster rc(wall(float(D), -100, 100, -100, 100, 1));
    double expected = 0;
    std::size_t returns = 0, rays = 0;
    for (std::uint64_t seed = 0; seed < 4; ++seed) {
      Scan scan;
      rc.scan(s, Eigen::Isometry3f::Identity(), seed, scan);
      for (int r = 0; r < s.channels(); ++r)
        for (int c = 0; c < s.horizontal_steps; ++c) {
          const Eigen::Vector3d d = s.direction(r, c).cast<double>();
          const double t = D / d.x(), signal = 0.2 * d.x() / (t * t);
          const double x = std::sqrt(0.1 / signal) / 40.0;
          expected += 0.98 / (1.0 + std::exp((x - 1.25) / (0.25 / std::log(9.0))));
          ++rays;
          returns += scan.points[std::size_t(r) * s.horizontal_steps + c].allFinite();
        }
    }
    expected /= double(rays);
    EXPECT_NEAR(double(returns) / double(rays), expected, 0.01) << "wall at " << D << " m";
  }
  // The band of the datasheet's reference: a 0.2 target is detected with p = 0.9 at 40 sqrt(2) m.
  EXPECT_NEAR(detection_probability(s.dropouts, 0.2f / float(2 * 40 * 40)), 0.9f, 1e-4f);
}

// Intensity = scale x reflectivity x cos(theta)^e / t^2: a plate at 5 m turned by theta about z.
TEST(SensorRealism, IntensityFallsWithIncidenceAsConfigured) {
  for (const float e : {1.0f, 2.0f}) {
    SensorModel s = with_footprint(fan(1, 1.0f));
    s.intensity.enabled = true;
    s.intensity.scale = 1000.0f;
    s.reflectivity.incidence_exponent = e;
    for (const double deg : {0.0, 30.0, 60.0, 75.0}) {
      const double th = deg * kPi / 180.0;
      TriangleMesh m;
      // A 2 m square through (5, 0, 0) with normal (-cos th, sin th, 0).
      const Eigen::Vector3f c(5, 0, 0), along(float(std::sin(th)), float(std::cos(th)), 0), up(0, 0, 1);
      m.vertices = {c - along - up, c + along - up, c + along + up, c - along + up};
      m.triangles = {{0, 1, 2}, {0, 2, 3}};
      m.labels = {1, 1};
      const RayCaster rc(m);
      Scan scan;
      rc.scan(s, Eigen::Isometry3f::Identity(), 0, scan);
      ASSERT_EQ(scan.intensity.size(), 1u);
      ASSERT_TRUE(scan.points[0].allFinite());
      EXPECT_NEAR(scan.intensity[0], 1000.0 * 0.2 * std::pow(std::cos(th), e) / 25.0, 1e-3 * 8.0) << deg << " deg, e " << e;
    }
  }
}

// Column c fires at ((c + 0.5) / w - 0.5) x period: moving at v along +x towards a wall at 5 m, the
// column's depth is 5 - v t (in its own frame); without motion every column sees 5 m.
TEST(SensorRealism, MotionDuringASweepMovesEachColumnToItsFiringTime) {
  SensorModel s = fan(360, 360.0f);
  const RayCaster rc(wall(5.0f, -100, 100, -100, 100, 0));
  Scan still, moving;
  rc.scan(s, Eigen::Isometry3f::Identity(), 0, still);
  s.motion.linear_velocity = Eigen::Vector3f(2.0f, 0, 0);
  s.motion.period = 0.1f;
  rc.scan(s, Eigen::Isometry3f::Identity(), 0, moving);
  int checked = 0;
  for (int c = 0; c < 360; ++c) {
    if (std::abs(s.azimuth_deg(c)) > 45.0f) continue;
    const double t = ((c + 0.5) / 360.0 - 0.5) * 0.1;
    EXPECT_NEAR(still.points[c].x(), 5.0, 1e-4);
    EXPECT_NEAR(moving.points[c].x(), 5.0 - 2.0 * t, 1e-4) << c;
    ++checked;
  }
  EXPECT_EQ(checked, 90);
}

TEST(SensorRealism, PresetsRealisticByDefaultIdealOnRequest) {
  const SensorModel real = load_sensor_model("os1-128");
  EXPECT_TRUE(real.realistic());
  EXPECT_TRUE(real.footprint.enabled());
  EXPECT_FLOAT_EQ(real.footprint.divergence_deg, 0.18f);
  EXPECT_TRUE(real.precision.enabled());
  EXPECT_TRUE(real.dropouts.enabled);
  EXPECT_TRUE(real.intensity.enabled);
  EXPECT_FALSE(real.motion.enabled());
  for (const char* clean : {"os1-128-ideal", "os1-64", "vlp-16"}) EXPECT_FALSE(load_sensor_model(clean).realistic()) << clean;
  const SensorModel ideal = load_sensor_model("os1-128-ideal");
  EXPECT_EQ(ideal.vertical_angles_deg, real.vertical_angles_deg);
  EXPECT_EQ(ideal.horizontal_steps, real.horizontal_steps);
  EXPECT_FLOAT_EQ(ideal.range_noise_sigma, 0.008f);
  // Each effect's off value turns it off.
  for (const char* off : {"footprint: {divergence_deg: 0.18, exit_diameter: 0.01, rays: 1}", "precision: {bands: []}",
                          "dropouts: {enabled: false}", "intensity: {enabled: false}",
                          "motion: {linear_velocity: [0, 0, 0], angular_velocity_deg: [0, 0, 0]}"})
    EXPECT_FALSE(parse_sensor_model(std::string(off) + "\n", "off.yaml").realistic()) << off;
  EXPECT_TRUE(parse_sensor_model("motion: {linear_velocity: [0, 0, 0.05]}\n", "on.yaml").motion.enabled());
}

TEST(SensorRealism, BadRealismKeysNameTheKey) {
  auto error_of = [](const std::string& yaml) {
    try {
      parse_sensor_model(yaml, "bad.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("footprint: {rays: 0}\n").find("footprint.rays"), std::string::npos);
  EXPECT_NE(error_of("footprint: {colour: 1}\n").find("footprint.colour"), std::string::npos);
  EXPECT_NE(error_of("dropouts: {enabled: maybe}\n").find("dropouts.enabled"), std::string::npos);
  EXPECT_NE(error_of("dropouts: {reference_probability: 1.5}\n").find("dropouts.reference_probability"), std::string::npos);
  EXPECT_NE(error_of("precision: {bands: [{max_range: 9, sigma: 0.01}, {max_range: 5, sigma: 0.02}]}\n").find("precision.bands"),
            std::string::npos);
  EXPECT_NE(error_of("motion: {linear_velocity: [1, 2]}\n").find("motion.linear_velocity"), std::string::npos);
  EXPECT_NE(error_of("reflectivity: {steel: 0}\n").find("reflectivity.steel"), std::string::npos);
  EXPECT_NE(error_of("intensity: 3\n").find("intensity"), std::string::npos);
}

// The clean preset reproduces the scans of the release before sensor realism byte for byte: the
// FNV-1a hashes below were taken from files written by that release's
// `trussseg simulate --scene ortho-test --sensor os1-128 --count 2 --seed 11`.
TEST(SensorRealism, IdealPresetReproducesThePreviousReleaseByteForByte) {
  TempDir dir("ideal");
  DatasetOptions o;
  o.scene = load_scene_spec("ortho-test");
  o.sensor = load_sensor_model("os1-128-ideal");
  o.seed = 11;
  o.count = 2;
  generate_dataset(o, dir.path);
  EXPECT_EQ(fnv1a(dir.path / "00000.pcd"), 0x0e0c594136adeca7ull);
  EXPECT_EQ(fnv1a(dir.path / "00001.pcd"), 0x8e9849f3d7290ce8ull);
}

// Realistic scans: a function of (seed, index) alone, byte-identical whatever the thread count, with
// an intensity field; returns are lost and blended, so they differ from the clean scans.
TEST(SensorRealism, RealisticDatasetsAreDeterministicWhateverTheThreads) {
  TempDir a("jobs1"), b("jobs2");
  DatasetOptions o;
  o.scene = load_scene_spec("ortho-test");
  o.sensor = load_sensor_model("os1-128");
  o.seed = 4;
  o.count = 4;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    generate_dataset(o, a.path);
  }
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    generate_dataset(o, b.path);
  }
  for (int i = 0; i < 4; ++i) {
    const std::string f = scan_file_name(i);
    EXPECT_EQ(fnv1a(a.path / f), fnv1a(b.path / f)) << f;
  }
  EXPECT_NE(fnv1a(a.path / "00000.pcd"), fnv1a(a.path / "00001.pcd"));
  const PointCloud c = read_pcd(a.path / "00000.pcd");
  ASSERT_EQ(c.fields.size(), 5u);
  EXPECT_EQ(c.fields[4].spec.name, "intensity");
  EXPECT_TRUE(is_complete_scan_file(a.path / "00000.pcd", o.sensor, true));
  EXPECT_FALSE(is_complete_scan_file(a.path / "00000.pcd", load_sensor_model("os1-128-ideal"), true));
  const auto z = c.scalar("z");
  const auto in = c.scalar("intensity");
  std::size_t returns = 0;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (!std::isfinite(z[i])) {
      EXPECT_EQ(in[i], 0.0) << i;
      continue;
    }
    ++returns;
    EXPECT_GT(in[i], 0.0) << i;
  }
  EXPECT_GT(returns, z.size() / 2);
}

// The simulator's speed-ups keep its output: the first scans of ortho-test seed 100 with the
// realistic and the clean OS1-128, written on two threads, hash as the files of the release before
// them did (FNV-1a of the bytes that release wrote), and every manifest entry, now hashed from the
// bytes in memory, matches the file on disk.
TEST(SensorRealism, ScansAreByteIdenticalToThePreviousRelease) {
  struct Case {
    const char* sensor;
    std::uint64_t hash[2];
  };
  const Case cases[] = {{"os1-128", {0xc403f025db2dd060ull, 0xbac2b671ad2b9374ull}},
                        {"os1-128-ideal", {0x3834dbc6bf224881ull, 0x561bef51cb33d005ull}}};
  for (const Case& k : cases) {
    TempDir dir(std::string("release_") + k.sensor);
    DatasetOptions o;
    o.scene = load_scene_spec("ortho-test");
    o.sensor = load_sensor_model(k.sensor);
    o.seed = 100;
    o.count = 2;
    {
      tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
      generate_dataset(o, dir.path);
    }
    for (int i = 0; i < 2; ++i) EXPECT_EQ(fnv1a(dir.path / scan_file_name(i)), k.hash[i]) << k.sensor << " scan " << i;
    EXPECT_TRUE(verify_dataset(dir.path).empty()) << k.sensor;
  }
}

// Tiny sensors (a column or two, a full turn) keep the neighbour search inside the scan.
TEST(SensorRealism, TinySensorsWithEveryEffect) {
  SensorModel s = load_sensor_model("os1-128");
  for (const int steps : {1, 2, 3}) {
    s.vertical_angles_deg = uniform_vertical_angles(2, 10.0f);
    s.horizontal_steps = steps;
    s.motion.linear_velocity = Eigen::Vector3f(0.1f, 0, 0);
    TriangleMesh m = wall(0.3f, -1, 1, -1, 1, 1);
    m.append(wall(2.0f, -5, 5, -5, 5, 0));
    const RayCaster rc(m);
    Scan scan;
    rc.scan(s, Eigen::Isometry3f::Identity(), 3, scan);
    ASSERT_EQ(scan.points.size(), std::size_t(2 * steps));
    ASSERT_EQ(scan.intensity.size(), std::size_t(2 * steps));
  }
}
