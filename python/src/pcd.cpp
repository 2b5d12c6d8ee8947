// read_pcd / write_pcd: the core's PCD reader and writer with numpy fields.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstring>
#include <filesystem>
#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/io/pcd.hpp"

namespace trussseg::python {
namespace {

py::dict read(const std::filesystem::path& path) {
  PointCloud cloud;
  {
    py::gil_scoped_release release;
    cloud = read_pcd(path);
  }
  return cloud_to_dict(std::move(cloud));
}

/// The PCD TYPE/SIZE of a numpy dtype; InputError for anything PCD cannot store.
FieldSpec spec_of(const std::string& name, const py::dtype& dt) {
  const char k = dt.kind();
  const int size = int(dt.itemsize());
  FieldSpec spec{name, ScalarKind::Float, size, 1};
  if (k == 'f' && (size == 4 || size == 8)) return spec;
  if ((k == 'i' || k == 'u') && (size == 1 || size == 2 || size == 4 || size == 8)) {
    spec.kind = k == 'i' ? ScalarKind::Int : ScalarKind::Uint;
    return spec;
  }
  if (k == 'b') return {name, ScalarKind::Uint, 1, 1};
  throw InputError("field '" + name + "': dtype " + dt.attr("name").cast<std::string>() + " cannot be stored in a PCD file");
}

void write(const std::string& path, const py::dict& fields, std::optional<std::uint32_t> width,
           std::optional<std::uint32_t> height, std::optional<std::vector<double>> viewpoint,
           const std::string& encoding) {
  const PcdEncoding enc = parse_pcd_encoding(encoding);
  if (fields.empty()) throw InputError(path + ": no fields to write");
  const py::module_ np = py::module_::import("numpy");
  PointCloud cloud;
  // The layout: as given, else from the shape of x (or of the first field): (N,) or (H, W).
  if (width.has_value() != height.has_value()) throw InputError(path + ": give both width and height, or neither");
  if (width) {
    cloud.width = *width;
    cloud.height = *height;
  } else {
    py::handle first = fields.contains("x") ? fields["x"] : (*fields.begin()).second;
    const py::array a = np.attr("asarray")(first);
    if (a.ndim() == 1) {
      cloud.width = std::uint32_t(a.shape(0));
    } else if (a.ndim() >= 2) {
      cloud.height = std::uint32_t(a.shape(0));
      cloud.width = std::uint32_t(a.shape(1));
    } else {
      throw InputError(path + ": a field is a scalar, expected an array per point");
    }
  }
  if (viewpoint) {
    if (viewpoint->size() != 7) throw InputError(path + ": viewpoint needs 7 numbers (tx ty tz qw qx qy qz)");
    std::copy(viewpoint->begin(), viewpoint->end(), cloud.viewpoint.begin());
  }
  const std::size_t n = cloud.size();
  for (const auto& [key, value] : fields) {
    if (!py::isinstance<py::str>(key))
      throw InputError(path + ": field names must be str, got " + std::string(py::str(py::type::handle_of(key).attr("__name__"))));
    const std::string name = field_name_bytes(key);
    py::array a = np.attr("asarray")(value);
    FieldSpec spec = spec_of(name, a.dtype());
    // Native byte order, C order: the bytes the writer takes.
    const py::dtype native = np.attr("dtype")(std::string(1, a.dtype().kind()) + std::to_string(a.dtype().itemsize()));
    a = np.attr("ascontiguousarray")(a, native);
    // (N,) or (H, W) per point, with a trailing axis of length COUNT for COUNT > 1.
    const std::vector<py::ssize_t> layout = cloud.organized()
                                                ? std::vector<py::ssize_t>{cloud.height, cloud.width}
                                                : std::vector<py::ssize_t>{py::ssize_t(n)};
    const auto rank = py::ssize_t(layout.size());
    bool ok = a.ndim() == rank || a.ndim() == rank + 1;
    for (py::ssize_t k = 0; ok && k < rank; ++k) ok = a.shape(k) == layout[k];
    if (ok && a.ndim() == rank + 1) spec.count = int(a.shape(rank));
    if (!ok || spec.count < 1) {
      std::string want = std::to_string(layout[0]);
      if (rank == 2) want += ", " + std::to_string(layout[1]);
      throw InputError("field '" + name + "': shape is not (" + want + ") or (" + want + ", COUNT)");
    }
    Field& f = cloud.add_field(spec);
    // The core's cloud owns its bytes: this copy is unavoidable.
    std::memcpy(f.bytes.data(), a.data(), f.bytes.size());
  }
  py::gil_scoped_release release;
  write_pcd(cloud, path, enc);
}

}  // namespace

void bind_pcd(py::module_& m) {
  m.def("read_pcd", &read, py::arg("path"),
        R"doc(Reads a PCD file (ascii, binary or binary_compressed).

Returns {"fields": {name: array}, "width": int, "height": int, "viewpoint": array(7)}. Each
field's array has the file's type (F4 -> float32, U1 -> uint8, ...), shape (height, width) for
organized clouds (height > 1) or (N,) otherwise, plus a trailing axis for COUNT > 1. The arrays own
the bytes the reader decoded (no further copy). Raises ValueError with a one-line message naming
the file for a missing, malformed or lying file.)doc");
  m.def("_write_pcd", &write, py::arg("path"), py::arg("fields"), py::arg("width") = py::none(),
        py::arg("height") = py::none(), py::arg("viewpoint") = py::none(), py::arg("encoding") = "binary",
        "Writes a PCD file from a dict of field arrays (see trussseg.write_pcd).");
}

}  // namespace trussseg::python
