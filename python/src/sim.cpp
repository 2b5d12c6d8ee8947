// simulate_scan and truss: the simulator's scans and the truss generator's meshes as numpy arrays.
#include <pybind11/stl.h>

#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/sim/dataset.hpp"
#include "trussseg/sim/pose_sampler.hpp"
#include "trussseg/sim/ray_caster.hpp"
#include "trussseg/sim/scene.hpp"
#include "trussseg/sim/sensor.hpp"
#include "trussseg/sim/truss.hpp"

namespace trussseg::python {
namespace {

/// A sensor-to-scene pose from a 4x4 matrix or 7 numbers tx ty tz qw qx qy qz (poses.csv's order).
SensorPose parse_pose(const py::handle& obj) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw InputError("pose: expected a 4x4 matrix or 7 numbers tx ty tz qw qx qy qz");
  const double* v = a.data();
  SensorPose pose;
  if (a.size() == 7 && a.ndim() == 1) {
    pose.position = Eigen::Vector3d(v[0], v[1], v[2]).cast<float>();
    Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (!(q.norm() > 1e-9)) throw InputError("pose: the quaternion is zero");
    pose.orientation = q.normalized().cast<float>();
  } else if (a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) {
    const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> m(v);
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    if (!((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-4) || r.determinant() < 0)
      throw InputError("pose: the upper-left 3x3 block is not a rotation");
    pose.position = m.topRightCorner<3, 1>().cast<float>();
    pose.orientation = Eigen::Quaterniond(r).normalized().cast<float>();
  } else {
    throw InputError("pose: expected a 4x4 matrix or 7 numbers tx ty tz qw qx qy qz");
  }
  if (!pose.position.allFinite() || !pose.orientation.coeffs().allFinite())
    throw InputError("pose: must be finite");
  if (pose.orientation.w() < 0) pose.orientation.coeffs() *= -1;
  return pose;
}

py::dict simulate(const std::string& scene_name, const std::string& sensor_name, const py::object& pose_obj,
                  std::uint64_t seed, std::size_t index, bool organized) {
  const SceneSpec spec = load_scene_spec(scene_name);
  const SensorModel sensor = load_sensor_model(sensor_name);
  std::optional<SensorPose> given;
  if (!pose_obj.is_none()) given = parse_pose(pose_obj);
  PointCloud cloud;
  SensorPose pose;
  std::uint64_t scene_seed = 0;
  {
    py::gil_scoped_release release;
    // Scan `index` of `trussseg simulate --seed seed` (generate_dataset's streams), with the drawn
    // pose replaced by the given one if any.
    scene_seed = spec.redraw_per_scan ? scan_seed(seed, index, ScanStream::Scene) : shared_scene_seed(seed);
    const Scene scene = build_scene(spec, scene_seed);
    pose = given ? *given : sample_sensor_pose(spec, scene, scan_seed(seed, index, ScanStream::Pose));
    const RayCaster caster(scene.mesh, spec.redraw_per_scan ? BvhQuality::Low : BvhQuality::Medium);  // as the dataset
    Scan scan;
    caster.scan(sensor, pose.transform(), scan_seed(seed, index, ScanStream::Noise), scan);
    cloud = scan_to_cloud(scan, organized);
  }
  py::dict out = cloud_to_dict(std::move(cloud));
  const auto& q = pose.orientation;
  const std::vector<double> p{pose.position.x(), pose.position.y(), pose.position.z(), q.w(), q.x(), q.y(), q.z()};
  out["pose"] = py::array_t<double>(7, p.data());
  out["scene_seed"] = scene_seed;
  return out;
}

py::dict truss(const std::string& layout, std::optional<std::vector<int>> cells, std::optional<std::vector<float>> size,
               float bar_length, float bar_width, const std::string& profile, float thickness, int tube_sides,
               const std::string& labels, float taper) {
  TrussParams p;
  p.layout = parse_truss_layout(layout, "layout");
  p.section.profile = parse_bar_profile(profile, "profile");
  p.labels = parse_label_mode(labels, "labels");
  p.bar_length = bar_length;
  p.section.width = bar_width;
  p.section.thickness = thickness;
  p.section.tube_sides = tube_sides;
  p.tower_taper = taper;
  if (cells.has_value() == size.has_value()) throw InputError("truss: give exactly one of cells and size");
  if (size) {
    if (size->size() != 3) throw InputError("truss: size needs 3 numbers (x, y, z in m)");
    const Eigen::Vector3f s((*size)[0], (*size)[1], (*size)[2]);
    p.cells = cells_for_size(s, bar_length, "size");
    p.tower_base = s.head<2>();
  } else {
    if (cells->size() != 3) throw InputError("truss: cells needs 3 integers (x, y, z)");
    p.cells = Eigen::Vector3i((*cells)[0], (*cells)[1], (*cells)[2]);
    p.tower_base = p.bar_length * p.cells.head<2>().cast<float>();
  }
  Truss t;
  {
    validate_truss_params(p, "truss");
    py::gil_scoped_release release;
    t = generate_truss(p);
  }
  py::dict out;
  out["vertices"] = to_numpy_rows(std::move(t.mesh.vertices));
  out["faces"] = to_numpy_rows(std::move(t.mesh.triangles));
  const py::ssize_t faces = py::ssize_t(t.mesh.labels.size());
  out["labels"] = to_numpy(std::move(t.mesh.labels), {faces});
  out["label_count"] = t.label_count;
  out["bars"] = t.bars.size();
  return out;
}

}  // namespace

void bind_sim(py::module_& m) {
  m.def("simulate_scan", &simulate, py::arg("scene") = "ortho-test", py::arg("sensor") = "os1-128",
        py::arg("pose") = py::none(), py::arg("seed") = 0, py::arg("index") = 0, py::arg("organized") = true,
        R"doc(Simulates one labelled LiDAR scan.

scene: a preset (ortho-test, crossed-test, train, train-trees, train-dense, family-N) or a scene
YAML path;
sensor: os1-128, os1-64, vlp-16 or a sensor YAML path; pose: None (drawn as the dataset does), a
4x4 sensor-to-scene matrix or 7 numbers tx ty tz qw qx qy qz. With pose=None the scan is, bit for
bit, file `index` of `trussseg simulate --scene SCENE --sensor SENSOR --seed SEED`.
Returns read_pcd's dict (fields x y z float32, label uint32; organized (channels, steps) with NaN
for no return, or returns only) plus "pose" (the 7 numbers used) and "scene_seed". The GIL is
released while the scene is built and cast. Raises ValueError for a bad scene, sensor or pose.)doc");
  m.def("truss", &truss, py::arg("layout") = "orthogonal", py::arg("cells") = py::none(), py::arg("size") = py::none(),
        py::arg("bar_length") = 2.0f, py::arg("bar_width") = 0.15f, py::arg("profile") = "box",
        py::arg("thickness") = 0.012f, py::arg("tube_sides") = 12, py::arg("labels") = "face",
        py::arg("taper") = 0.4f,
        R"doc(Generates a lattice structure (`trussseg truss`): layout orthogonal | crossed | tower | warren | pratt | k | space,
either
cells (NX, NY, NZ; tower: NZ levels) or size (metres, rounded to whole bars), bar_length (node
spacing, m), bar_width, profile box | tube | angle | ibeam | channel, thickness (angle, ibeam,
channel plates), tube_sides, labels
face | bar, taper (tower). Returns {"vertices": (V, 3) float32, "faces": (F, 3) int32,
"labels": (F,) uint32, "label_count", "bars"}; the arrays own the generator's buffers (no copy).
Raises ValueError naming the bad parameter.)doc");
}

}  // namespace trussseg::python
