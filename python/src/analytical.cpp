// AnalyticalSegmenter: the core's analytical method on numpy points.
#include <pybind11/stl.h>

#include <chrono>
#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "trussseg/core/stagger.hpp"
#include "trussseg/seg/analytical.hpp"
#include "trussseg/config/analytical_config_yaml.hpp"
#include "trussseg/method/make_segmenter.hpp"

namespace trussseg::python {
namespace {

/// The config the CLI's --mode / --config / --no-return would give: the arguments as a
/// method::MethodSpec, whose config is None, a YAML file path or a dict of keys (the keys of
/// configs/analytical/default.yaml, given to the same parser as a file's).
AnalyticalConfig make_config(const std::optional<std::string>& mode, const py::object& config, const std::string& no_return) {
  method::MethodSpec spec;
  spec.analytical.mode = mode.value_or("");
  spec.no_return = parse_no_return(no_return);
  if (py::isinstance<py::dict>(config))  // JSON is YAML
    spec.analytical.config_text = py::str(py::module_::import("json").attr("dumps")(config));
  else if (!config.is_none())
    spec.analytical.config = py::str(py::module_::import("os").attr("fspath")(config));
  return method::analytical_config(spec);
}

py::dict cluster_dict(const ClusterReport& c) {
  py::dict d;
  d["size"] = c.size;
  d["eigenvalues"] = std::vector<float>(c.eigenvalues.data(), c.eigenvalues.data() + 3);
  d["main_axis"] = std::vector<float>(c.main_axis.data(), c.main_axis.data() + 3);
  d["normal"] = std::vector<float>(c.normal.data(), c.normal.data() + 3);
  d["centroid"] = std::vector<float>(c.centroid.data(), c.centroid.data() + 3);
  d["extent"] = c.extent;
  d["ratio"] = c.ratio;
  d["ratio_ok"] = c.ratio_ok;
  d["magnitude_ok"] = c.magnitude_ok;
  d["accepted"] = c.accepted;
  d["support"] = c.support;
  return d;
}

class PyAnalyticalSegmenter {
 public:
  PyAnalyticalSegmenter(const std::optional<std::string>& mode, const py::object& config, const std::string& no_return,
                        std::vector<int> pixel_shift_by_row)
      : segmenter_(make_config(mode, config, no_return)), shifts_(std::move(pixel_shift_by_row)) {}

  py::array_t<std::uint8_t> segment(const py::handle& points) {
    const PointsInput in = points_input(points, "points");
    AnalyticalResult r;
    double call_ms = 0;
    {
      // The core keeps no state between calls, so other Python threads may run (and even call this
      // same segmenter) meanwhile; `in` holds a reference to the array it reads.
      py::gil_scoped_release release;
      const auto start = std::chrono::steady_clock::now();
      r = shifts_.empty() ? segmenter_.segment(in.points, in.width, in.height) : destaggered_segment(in);
      call_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    }
    py::array_t<std::uint8_t> mask = to_numpy(std::move(r.pred), in.leading_shape);
    last_ = std::move(r);
    last_call_ms_ = call_ms;
    last_shape_ = in.leading_shape;
    last_copied_ = in.copied;
    return mask;
  }

  /// Built on demand, so that segment() never pays for the conversion.
  py::object last_result() const {
    if (!last_) return py::none();
    py::dict d;
    d["plane_found"] = last_->plane_found;
    d["plane"] = last_->plane_found
                     ? py::object(py::cast(std::vector<float>(last_->plane.data(), last_->plane.data() + 4)))
                     : py::object(py::none());
    py::list clusters;
    for (const auto& c : last_->clusters) clusters.append(cluster_dict(c));
    d["clusters"] = clusters;
    d["coarse_ground"] = per_point(last_->coarse_ground);
    d["region"] = per_point(last_->region);
    py::dict timings;
    for (const auto& [name, ms] : last_->timings.stages()) timings[py::str(name)] = ms;
    d["timings_ms"] = timings;
    d["call_ms"] = last_call_ms_;
    d["input_copied"] = last_copied_;
    return d;
  }

  std::string config_yaml() const { return to_yaml(segmenter_.config()); }

 private:
  /// A copy in the input's leading shape, or None where the stage did not run (no value per point).
  template <typename T>
  py::object per_point(const std::vector<T>& values) const {
    py::ssize_t n = 1;
    for (auto s : last_shape_) n *= s;
    if (py::ssize_t(values.size()) != n) return py::none();
    return py::array_t<T>(last_shape_, values.data());
  }

  // A staggered scan segmented in destaggered order (core/stagger.hpp), its per-point results put
  // back in the caller's.
  AnalyticalResult destaggered_segment(const PointsInput& in) const {
    const std::vector<std::size_t> order = destagger_order(std::uint32_t(in.width), std::uint32_t(in.height), shifts_);
    AnalyticalResult r = segmenter_.segment(permuted(in.points, order), std::uint32_t(in.width), std::uint32_t(in.height));
    r.pred = unpermuted(r.pred, order);
    if (r.coarse_ground.size() == order.size()) r.coarse_ground = unpermuted(r.coarse_ground, order);
    if (r.region.size() == order.size()) r.region = unpermuted(r.region, order);
    return r;
  }

  AnalyticalSegmenter segmenter_;
  std::vector<int> shifts_;
  std::optional<AnalyticalResult> last_;
  double last_call_ms_ = 0;
  std::vector<py::ssize_t> last_shape_;
  bool last_copied_ = false;
};

}  // namespace

void bind_analytical(py::module_& m) {
  py::class_<PyAnalyticalSegmenter>(m, "AnalyticalSegmenter", R"doc(The paper's analytical method (coarse voxel
grid + RANSAC plane, region growing with eigen tests, density filter) and the improved mode.

mode: one of analytical_modes() (default: the config's own mode, else "improved").
config: None, a YAML file path or a dict of keys as in configs/analytical/default.yaml; with a
mode, the mode's preset is the base and the config's keys override it (the CLI's --mode --config).
no_return: which points are no returns (background): "auto" (NaN, and points at exactly the
origin: the default), "nan" (NaN only) or "zero" (as auto for plain points; the CLI's --no-return).
pixel_shift_by_row: for staggered Ouster scans (the driver's own column order), the sensor
metadata's pixel_shift_by_row (one per row, or a pattern such as [12, 4, -4, -12]); each (H, W, 3)
cloud is destaggered to segment and its results returned in its own order (the CLI's
--pixel-shift-by-row). Default: the clouds are destaggered already.
Raises ValueError naming the key for an unknown mode, key or a nonsense value.)doc")
      .def(py::init<const std::optional<std::string>&, const py::object&, const std::string&, std::vector<int>>(),
           py::arg("mode") = py::none(), py::arg("config") = py::none(), py::arg("no_return") = "auto",
           py::arg("pixel_shift_by_row") = std::vector<int>{})
      .def("segment", &PyAnalyticalSegmenter::segment, py::arg("points"),
           R"doc(Segments one cloud: points is an (N, 3) or (H, W, 3) float32/float64 array (NaN = no return;
(H, W, 3) with H > 1 is an organized scan and uses range-image neighbourhoods, as the CLI does for
organized PCD files). Returns a uint8 mask of shape (N,) or (H, W): 1 structure, 0 background
(NaN points 0). A float32 C-contiguous array is read in place; other input is converted to one
first. The GIL is released while the core runs. Raises ValueError for a wrong dtype or shape, an
empty array or one without a finite point.)doc")
      .def_property_readonly("last_result", &PyAnalyticalSegmenter::last_result,
                             R"doc(Details of the last segment() call (None before the first): plane_found, plane [a, b, c, d]
(n.x + d = 0) or None, clusters (a dict per tested region: size, eigenvalues, main_axis, normal,
centroid, extent, ratio, ratio_ok, magnitude_ok, accepted, support), coarse_ground and region
arrays (per point), timings_ms (per stage, the core's own), call_ms (the core call as timed by the
binding) and input_copied.)doc")
      .def_property_readonly("config_yaml", &PyAnalyticalSegmenter::config_yaml,
                             "The effective configuration as YAML (every key, with a comment each).");
  m.def("analytical_modes", &analytical_mode_names, "Names of the analytical presets, paper order first.");
}

}  // namespace trussseg::python
