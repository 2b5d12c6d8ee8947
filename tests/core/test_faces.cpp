// Face instances, the face map and their files against known geometry: a box bar of known width
// cast by the realistic sensor model (its faces labelled by the generator), coplanar strips of
// known extent, faces seen from known poses.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <unistd.h>

#include "trussseg/core/error.hpp"
#include "trussseg/eval/face_metrics.hpp"
#include "trussseg/faces/face_instances.hpp"
#include "trussseg/io/face_map_file.hpp"
#include "trussseg/io/poses_csv.hpp"
#include "trussseg/map/face_map.hpp"
#include "trussseg/sim/bar.hpp"
#include "trussseg/sim/face_truth.hpp"
#include "trussseg/sim/ray_caster.hpp"
#include "trussseg/sim/sensor.hpp"

using namespace trussseg;
namespace fs = std::filesystem;

namespace {

constexpr float kDeg = 3.14159265f / 180.0f;

float angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::min(1.0f, std::abs(a.normalized().dot(b.normalized())))) / kDeg;
}

/// A 0.15 m box bar, 2 m long, standing 3 m in front of the sensor and turned 45 deg about its
/// axis so that two faces are seen alike, scanned by the realistic OS1-128 model. (At a grazing
/// angle a face loses its edge row to the other face: docs/guide/faces.md.)
struct BarScan {
  Bar bar;
  TriangleMesh mesh;
  Scan scan;
  explicit BarScan(const std::string& sensor = "os1-128") {
    bar.a = {3, -0.2f, -1.0f};
    bar.b = {3, -0.2f, 1.0f};
    bar.side = Eigen::Vector3f(std::cos(45 * kDeg), std::sin(45 * kDeg), 0);
    bar.section.width = 0.15f;
    append_bar_mesh(mesh, bar, LabelMode::Face);
    RayCaster(mesh).scan(load_sensor_model(sensor), Eigen::Isometry3f::Identity(), 7, scan);
  }
};

}  // namespace

TEST(Faces, FitOfAUniformStripGivesItsPlaneAndRectangle) {
  // A 0.15 x 1.5 m strip on a tilted plane at 5 m, sampled every 5 mm.
  const Eigen::Vector3f n = Eigen::Vector3f(1, 0.3f, 0.2f).normalized();
  const Eigen::Vector3f axis = n.cross(Eigen::Vector3f::UnitZ()).normalized(), across = n.cross(axis);
  const Eigen::Vector3f centre = -5 * n;
  std::vector<Eigen::Vector3f> pts;
  std::vector<std::int32_t> idx;
  for (float s = -0.75f; s <= 0.75f; s += 0.005f)
    for (float t = -0.0745f; t <= 0.075f; t += 0.001f) {
      idx.push_back(std::int32_t(pts.size()));
      pts.push_back(centre + s * axis + t * across);
    }
  FaceFitConfig exact;
  exact.footprint_share = 0;  // a sampled strip has no beam footprint
  const Face f = fit_face(pts, idx, Eigen::Vector3f::Zero(), exact);
  EXPECT_LT(angle_deg(f.normal, n), 0.1f);
  EXPECT_GT(f.normal.dot(-centre), 0) << "faces the sensor";
  EXPECT_LT(angle_deg(f.axis, axis), 0.1f);
  EXPECT_NEAR(f.width, 0.15f, 0.005f);
  EXPECT_NEAR(f.length, 1.5f, 0.006f);
  EXPECT_LT((f.centre - centre).norm(), 0.005f);
  EXPECT_LT(f.residual, 1e-4f);
}

/// Every face of the bar in view matched at IoU >= 0.5, within the tolerances, all on one bar.
void expect_bar_faces(const std::string& sensor, float normal_deg, float width_m) {
  SCOPED_TRACE(sensor);
  const BarScan b(sensor);
  std::vector<std::uint8_t> mask(b.scan.labels.size());
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = b.scan.labels[i] > 0;
  const FaceInstances inst = segment_faces(b.scan.points, mask, int(b.scan.width), int(b.scan.height));
  const FaceScore score = match_faces(inst.face, b.scan.labels);
  ASSERT_GE(score.truth.size(), 2u) << "two faces of the bar are in view";
  const std::vector<TruthFace> truth = truth_faces(b.mesh);
  std::set<std::int32_t> bars;
  for (const auto& m : score.truth) {
    ASSERT_GE(m.face, 0) << "face label " << m.label << " (" << m.truth_points << " points) unmatched, IoU " << m.iou;
    const Face& f = inst.faces[std::size_t(m.face)];
    EXPECT_LT(angle_deg(f.normal, truth[m.label].normal), normal_deg) << m.label;
    EXPECT_NEAR(f.width, 0.15f, width_m) << m.label;
    EXPECT_LT(angle_deg(f.axis, b.bar.b - b.bar.a), 2.0f) << m.label;
    bars.insert(f.bar);
  }
  EXPECT_EQ(bars.size(), 1u) << "the faces of one box are one bar";
}

TEST(Faces, BoxBarScannedByTheRealisticSensorGivesItsFacesOnOneBar) {
  // The realistic sensor's 1.5 cm noise along the rays widens a face seen at 45 deg by 2 cm (the
  // median over the validation scans is under 1 cm: docs/results/faces.md).
  expect_bar_faces("os1-128", 4.0f, 0.03f);
}

TEST(Faces, TruthFacesOfABoxBarAreItsSidesAndCaps) {
  const BarScan b;
  const std::vector<TruthFace> t = truth_faces(b.mesh);
  ASSERT_EQ(t.size(), 7u);  // label 0 + 6 faces
  for (int l = 1; l <= 4; ++l) {
    EXPECT_NEAR(t[std::size_t(l)].width, 0.15f, 1e-4f);
    EXPECT_NEAR(t[std::size_t(l)].length, 2.0f, 1e-4f);
    EXPECT_LT(angle_deg(t[std::size_t(l)].axis, Eigen::Vector3f::UnitZ()), 0.01f);
    EXPECT_NEAR(distance_to_face(t[std::size_t(l)], t[std::size_t(l)].centre + 0.01f * t[std::size_t(l)].normal), 0.01f, 1e-5f);
  }
  EXPECT_NEAR(t[5].length, 0.15f, 1e-4f);  // the caps are squares
}

TEST(Faces, CoplanarStripsOfBarsMeetingAtANodeAreSplitApart) {
  // One plane at 3 m holding four bars' faces 0.15 m wide: lower and upper vertical (the node
  // square belongs to the upper), left and right horizontal, sampled every 1 cm.
  std::vector<Eigen::Vector3f> pts;
  std::vector<std::uint32_t> label;
  for (float x = -1.2f; x <= 1.5f; x += 0.01f)
    for (float y = -2.0f; y <= 2.5f; y += 0.01f) {
      const bool vertical = std::abs(x) < 0.075f, horizontal = std::abs(y) < 0.075f;
      if (!vertical && !horizontal) continue;
      pts.emplace_back(x, y, -3.0f);
      label.push_back(vertical ? (y < -0.075f ? 1 : 2) : (x < 0 ? 3 : 4));
    }
  const FaceInstances inst = segment_faces(pts, {}, 0, 0);
  const FaceScore score = match_faces(inst.face, label);
  ASSERT_EQ(score.truth.size(), 4u);
  for (const auto& m : score.truth) EXPECT_GE(m.face, 0) << "strip " << m.label << " IoU " << m.iou;
}

TEST(Faces, BadInputIsAnInputError) {
  const std::vector<Eigen::Vector3f> pts(10, Eigen::Vector3f::Zero());
  const std::vector<std::uint8_t> mask(3, 1);
  EXPECT_THROW(segment_faces(pts, mask, 0, 0), InputError);
  FaceInstancesConfig c;
  c.junction_ratio = 0.5f;
  EXPECT_THROW(segment_faces(pts, {}, 0, 0, c), InputError);
  // Degenerate input (all points equal, none finite) gives no faces and no crash.
  EXPECT_TRUE(segment_faces(pts, {}, 0, 0).faces.empty());
  const std::vector<Eigen::Vector3f> nan(10, Eigen::Vector3f::Constant(NAN));
  EXPECT_TRUE(segment_faces(nan, {}, 0, 0).faces.empty());
}

TEST(FaceMetrics, MatchesAtPointIoU) {
  const std::vector<std::uint32_t> label{1, 1, 1, 1, 2, 2, 0, 3, 3};
  const std::vector<std::int32_t> face{0, 0, 0, -1, 1, 1, 1, 2, -1};
  const FaceScore s = match_faces(face, label, 2);
  ASSERT_EQ(s.truth.size(), 3u);
  EXPECT_EQ(s.truth[0].face, 0);  // 3 / 4
  EXPECT_NEAR(s.truth[0].iou, 0.75, 1e-12);
  EXPECT_EQ(s.truth[1].face, 1);  // 2 / 3
  EXPECT_EQ(s.truth[2].face, 2);  // 1 / 2: exactly the threshold
  EXPECT_EQ(s.matched, 3u);
  EXPECT_EQ(match_faces(face, label, 3).truth.size(), 1u);
  EXPECT_THROW(match_faces(face, std::vector<std::uint32_t>(2)), InputError);
}

namespace {

Eigen::Isometry3f pose(const Eigen::Vector3f& t, float yaw_deg) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() = Eigen::AngleAxisf(yaw_deg * kDeg, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  T.translation() = t;
  return T;
}

/// The part [from, to] (m along the axis) of a vertical face 0.15 m wide centred on `centre`
/// (world), facing `normal`, as a sensor at `sensor_to_world` sees it.
Face seen(const Eigen::Vector3f& centre, const Eigen::Vector3f& normal, float from, float to,
          const Eigen::Isometry3f& sensor_to_world) {
  const Eigen::Isometry3f to_sensor = sensor_to_world.inverse();
  Face f;
  f.centre = to_sensor * (centre + Eigen::Vector3f::UnitZ() * (0.5f * (from + to)));
  f.normal = to_sensor.linear() * normal;
  f.axis = to_sensor.linear() * Eigen::Vector3f::UnitZ();
  f.width = 0.15f, f.length = to - from, f.points = 200, f.bar = 0;
  return f;
}

}  // namespace

TEST(FaceMap, ViewsOfOneFaceMergeAndGrowAndOtherFacesStayApart) {
  const Eigen::Vector3f c(4, 1, 1), nx = Eigen::Vector3f::UnitX(), ny = Eigen::Vector3f::UnitY();
  const Eigen::Isometry3f p1 = pose({8, 0.5f, 1}, 20), p2 = pose({7, 3, 0.5f}, -75);
  FaceMap map;
  // Scan 1 sees the lower 60 % of the +x face and the +y face of the same bar (0.075 m across).
  const Face a1 = seen(c, nx, -1.0f, 0.2f, p1), b1 = seen(c + Eigen::Vector3f(-0.075f, 0.075f, 0), ny, -1, 1, p1);
  map.add_scan(std::vector<Face>{a1, b1}, p1);
  // Scan 2 sees the upper 60 % of the +x face.
  map.add_scan(std::vector<Face>{seen(c, nx, -0.2f, 1.0f, p2)}, p2);
  ASSERT_EQ(map.faces().size(), 2u);
  const MapFace& a = map.faces()[0];
  EXPECT_EQ(a.views, 2u);
  EXPECT_NEAR(a.length, 2.0f, 1e-3f) << "the extents are united";
  EXPECT_LT((a.centre - c).norm(), 1e-3f);
  EXPECT_LT(angle_deg(a.normal, nx), 0.01f);
  EXPECT_EQ(map.faces()[1].views, 1u);
  EXPECT_EQ(map.bars().size(), 1u) << "scan 1 saw both faces on one bar";
  // The same scan again and again: no new faces, memory does not grow with the views.
  for (int k = 0; k < 10; ++k) map.add_scan(std::vector<Face>{seen(c, nx, -0.2f, 1.0f, p2)}, p2);
  const std::size_t bytes = map.memory_bytes();
  for (int k = 0; k < 50; ++k) map.add_scan(std::vector<Face>{seen(c, nx, -0.2f, 1.0f, p2)}, p2);
  EXPECT_EQ(map.faces().size(), 2u);
  EXPECT_EQ(map.faces()[0].views, 62u);
  EXPECT_LE(map.memory_bytes(), bytes + 64);
  // The collinear face of the bar above (meeting end to end at a node) is a face of its own.
  map.add_scan(std::vector<Face>{seen(c + Eigen::Vector3f(0, 0, 2), nx, -1, 1, p1)}, p1);
  EXPECT_EQ(map.faces().size(), 3u);
  Eigen::Isometry3f bad = p1;
  bad.translation().x() = NAN;
  EXPECT_THROW(map.add_scan(std::vector<Face>{a1}, bad), InputError);
}

TEST(FaceMap, JsonRoundTripAndBadFiles) {
  const fs::path dir = fs::temp_directory_path() / ("trussseg_face_map_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  FaceMap map;
  const Eigen::Isometry3f p = pose({5, 0, 1}, 10);
  map.add_scan(std::vector<Face>{seen({1, 2, 3}, Eigen::Vector3f::UnitX(), -1, 1, p)}, p);
  write_face_map_json(map, dir / "map.json");
  const FaceMapFile back = read_face_map_json(dir / "map.json");
  ASSERT_EQ(back.faces.size(), 1u);
  EXPECT_EQ(back.scans, 1u);
  EXPECT_LT((back.faces[0].centre - map.faces()[0].centre).norm(), 1e-4f);
  EXPECT_LT(angle_deg(back.faces[0].normal, map.faces()[0].normal), 0.01f);
  EXPECT_NEAR(back.faces[0].length, 2.0f, 1e-4f);
  EXPECT_EQ(back.faces[0].views, 1u);
  EXPECT_EQ(back.faces[0].bar, 0);
  // Version 1 (an object per face) is still read.
  std::ofstream(dir / "v1.json") << R"({"format": "trussseg-face-map", "version": 1, "scans": 4, "faces": [{"centre": [1, 2, 3],
    "normal": [0, 0, 1], "axis": [1, 0, 0], "width": 0.1, "length": 2, "residual": 0.001, "views": 3, "points": 80,
    "bar": 0, "shape": "curved"}]})";
  const FaceMapFile v1 = read_face_map_json(dir / "v1.json");
  ASSERT_EQ(v1.faces.size(), 1u);
  EXPECT_EQ(v1.scans, 4u);
  EXPECT_EQ(v1.faces[0].views, 3u);
  EXPECT_EQ(v1.faces[0].shape, FaceShape::Curved);
  EXPECT_EQ(v1.faces[0].centre, Eigen::Vector3f(1, 2, 3));
  for (const char* bad : {R"({"format": "trussseg-face-map", "version": 1, "scans": 1, "faces": [{}]})",
                          R"({"format": "trussseg-face-map", "version": 2, "scans": 1, "columns": ["cx"], "faces": []})",
                          R"({"format": "trussseg-face-map", "version": 3, "scans": 1, "faces": []})"}) {
    std::ofstream(dir / "bad.json") << bad;
    try {
      read_face_map_json(dir / "bad.json");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.json: "), std::string::npos) << e.what();
    }
  }
  std::ofstream(dir / "text.json") << "not json";
  EXPECT_THROW(read_face_map_json(dir / "text.json"), InputError);
  fs::remove_all(dir);
}

TEST(PosesCsv, ReadsTheSimulatorsPosesAndNamesBadLines) {
  const fs::path dir = fs::temp_directory_path() / ("trussseg_poses_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "poses.csv") << "index,file,tx,ty,tz,qw,qx,qy,qz,scene_seed\n"
                                    << "0,00000.pcd,1,2,3,1,0,0,0,42\n"
                                    << "1,00001.pcd,0,0,0,0,0,0,2,42\n";
  const auto poses = read_poses_csv(dir / "poses.csv");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[0].file, "00000.pcd");
  EXPECT_EQ(poses[0].scene_seed, 42u);
  EXPECT_LT((poses[0].sensor_to_world * Eigen::Vector3f::Zero() - Eigen::Vector3f(1, 2, 3)).norm(), 1e-6f);
  // qz = 2 normalized: a half turn about z.
  EXPECT_LT((poses[1].sensor_to_world * Eigen::Vector3f::UnitX() + Eigen::Vector3f::UnitX()).norm(), 1e-6f);
  std::ofstream(dir / "bad.csv") << "index,file,tx,ty,tz,qw,qx,qy,qz\n0,a.pcd,1,2,x,1,0,0,0\n";
  try {
    read_poses_csv(dir / "bad.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:2: 'x'"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "header.csv") << "a,b\n";
  EXPECT_THROW(read_poses_csv(dir / "header.csv"), InputError);
  fs::remove_all(dir);
}
