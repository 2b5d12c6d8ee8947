// LearnedSegmenter: the learned methods through the method library (method::make_segmenter) and the
// same plugin the CLI loads, found next to this module's own file (the build copies it there, and pip
// installs it with the module).
#include <dlfcn.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <mutex>

#include "arrays.hpp"
#include "bindings.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/method/make_segmenter.hpp"

namespace trussseg::python {
namespace {

/// The plugin in this module's directory (empty without libtorch).
std::filesystem::path plugin_file() {
#ifdef TRUSSSEG_LEARN_PLUGIN_NAME
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&plugin_file), &info) && info.dli_fname)
    return std::filesystem::absolute(info.dli_fname).parent_path() / TRUSSSEG_LEARN_PLUGIN_NAME;
#endif
  return {};
}

class PyLearnedSegmenter {
 public:
  PyLearnedSegmenter(const std::filesystem::path& model_dir, const std::string& threshold, const std::string& device,
                     int points, int votes, const std::string& no_return, std::vector<int> pixel_shift_by_row) {
    method::MethodSpec spec;
    spec.method = method::Method::Learned;
    spec.learned.model_dir = model_dir.string();
    spec.learned.threshold = threshold;
    spec.learned.device = device;
    spec.learned.points = points;
    spec.learned.votes = votes;
    spec.no_return = parse_no_return(no_return);
    spec.pixel_shift_by_row = std::move(pixel_shift_by_row);
    spec.plugin_file = plugin_file();
    if (points < 0) throw InputError("points: must be at least 0 (0 = the model's own)");
    py::gil_scoped_release release;  // loading libtorch and the weights takes a while
    segment_ = method::make_segmenter(spec);
  }

  py::array_t<std::uint8_t> segment(const py::handle& points) {
    const PointsInput in = points_input(points, "points");
    method::CloudDecision d;
    {
      py::gil_scoped_release release;
      // The plugin's interface takes a cloud: one copy of the points into its x y z fields.
      const PointCloud cloud = make_xyz_cloud(in.points, in.height > 1 ? std::uint32_t(in.width) : 0,
                                              in.height > 1 ? std::uint32_t(in.height) : 1);
      // One scan at a time per model (the CLI never runs one model from two threads); taken
      // without the GIL, so a thread waiting here never blocks one that holds the lock.
      const std::lock_guard<std::mutex> lock(mutex_);
      d = segment_(cloud);
    }
    last_score_ = to_numpy(std::move(d.score), in.leading_shape);
    return to_numpy(std::move(d.pred), in.leading_shape);
  }

  py::object last_score() const { return last_score_; }

 private:
  method::CloudSegmenter segment_;
  std::mutex mutex_;
  py::object last_score_ = py::none();
};

}  // namespace

void bind_learned(py::module_& m) {
  py::class_<PyLearnedSegmenter>(m, "LearnedSegmenter", R"doc(A trained PointNet / PointNet++ model (a model
directory such as models/pointnet2-vnc), run through the same plugin as `trussseg segment --method
learned` (libtorch is loaded on first use only).

threshold: "pr", "roc" (the model's chosen thresholds) or a number in [0, 1]; device: "cpu" or
"cuda[:N]"; points: samples per scan (0 = the model's own); votes: passes averaged per scan (0 =
the model's own); no_return, pixel_shift_by_row: as for AnalyticalSegmenter. Raises ValueError for a bad model directory or option, or when this build has no
libtorch.)doc")
      .def(py::init<const std::filesystem::path&, const std::string&, const std::string&, int, int, const std::string&,
                    std::vector<int>>(),
           py::arg("model_dir"), py::arg("threshold") = "pr", py::arg("device") = "cpu", py::arg("points") = 0,
           py::arg("votes") = 0, py::arg("no_return") = "auto", py::arg("pixel_shift_by_row") = std::vector<int>{})
      .def("segment", &PyLearnedSegmenter::segment, py::arg("points"),
           R"doc(Segments one cloud given as for AnalyticalSegmenter.segment; returns the uint8 mask of shape
(N,) or (H, W). The scores are in last_score. The GIL is released while the model runs.)doc")
      .def_property_readonly("last_score", &PyLearnedSegmenter::last_score,
                             "Per-point scores in [0, 1] of the last segment() call (None before).");
}

}  // namespace trussseg::python
