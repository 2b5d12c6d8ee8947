// faces: face and bar instances of the structure points (include/trussseg/faces/face_instances.hpp).
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/faces/face_instances.hpp"

namespace trussseg::python {
namespace {

py::list vec(const Eigen::Vector3f& v) { return py::cast(std::vector<float>{v.x(), v.y(), v.z()}); }

py::dict faces(const py::handle& points, const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& mask,
               std::vector<int> pixel_shift_by_row) {
  const PointsInput in = points_input(points, "points");
  if (std::size_t(mask.size()) != in.points.size())
    throw InputError("mask: " + std::to_string(mask.size()) + " values for " + std::to_string(in.points.size()) +
                     " points");
  FaceInstances r;
  {
    py::gil_scoped_release release;  // the core keeps no state between calls
    FaceInstancesConfig config;
    config.pixel_shift_by_row = std::move(pixel_shift_by_row);
    r = segment_faces(in.points, {mask.data(), std::size_t(mask.size())}, in.width, in.height, config);
  }
  py::list list;
  for (const Face& f : r.faces) {
    py::dict d;
    d["centre"] = vec(f.centre), d["normal"] = vec(f.normal), d["axis"] = vec(f.axis);
    d["width"] = f.width, d["length"] = f.length, d["residual"] = f.residual;
    d["points"] = f.points, d["bar"] = f.bar;
    d["shape"] = f.shape == FaceShape::Curved ? "curved" : "planar";
    list.append(d);
  }
  py::dict out;
  out["face"] = to_numpy(std::move(r.face), in.leading_shape);
  out["bar"] = to_numpy(std::move(r.bar), in.leading_shape);
  out["faces"] = list;
  out["bars"] = r.bars.size();
  return out;
}

}  // namespace

void bind_faces(py::module_& m) {
  m.def("faces", &faces, py::arg("points"), py::arg("mask"), py::arg("pixel_shift_by_row") = std::vector<int>{},
        "Face and bar instances of the structure points (mask != 0): {'face', 'bar': int32 per point "
        "(-1 none), 'faces': [{'centre', 'normal', 'axis', 'width', 'length', 'residual', 'points', "
        "'bar', 'shape'}], 'bars': count}. pixel_shift_by_row: a staggered scan's row shifts, as for AnalyticalSegmenter.");
}

}  // namespace trussseg::python
