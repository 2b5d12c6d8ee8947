#include "arrays.hpp"

#include <cmath>

#include "bindings.hpp"
#include "trussseg/core/coordinates.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/io/cloud_checks.hpp"

namespace trussseg::python {

PointsInput points_input(const py::handle& obj, const std::string& name) {
  if (!py::isinstance<py::array>(obj))
    throw InputError(name + ": expected a numpy array of shape (N, 3) or (H, W, 3), got " +
                     std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  const auto a = py::reinterpret_borrow<py::array>(obj);
  const py::dtype dt = a.dtype();
  if (dt.kind() != 'f' || (dt.itemsize() != 4 && dt.itemsize() != 8))
    throw InputError(name + ": dtype " + dt.attr("name").cast<std::string>() + " is not float32 or float64");
  const bool shape_ok = (a.ndim() == 2 && a.shape(1) == 3) || (a.ndim() == 3 && a.shape(2) == 3);
  if (!shape_ok) {
    std::string shape;
    for (py::ssize_t k = 0; k < a.ndim(); ++k) shape += (k ? ", " : "") + std::to_string(a.shape(k));
    throw InputError(name + ": shape (" + shape + ") is not (N, 3) or (H, W, 3)");
  }
  // float64 beyond float32's range would become +-Inf, a no-return, without a word: the range check
  // of the float32 points comes too late for it.
  if (dt.itemsize() == 8) {
    const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!d) throw py::error_already_set();
    for (py::ssize_t i = 0; i < d.size(); ++i)
      if (const double v = d.data()[i]; std::isfinite(v) && std::abs(v) > kMaxCoordinate)
        throw_out_of_range(std::size_t(i / 3), int(i % 3), v, name);
  }
  PointsInput in;
  in.leading_shape.assign(a.shape(), a.shape() + a.ndim() - 1);
  if (a.ndim() == 3 && a.shape(0) > 1) {
    in.height = int(a.shape(0));
    in.width = int(a.shape(1));
  }
  constexpr int kInPlace = py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_ | py::detail::npy_api::NPY_ARRAY_ALIGNED_;
  const bool aligned = a.flags() & py::detail::npy_api::NPY_ARRAY_ALIGNED_;
  in.copied = !(dt.itemsize() == 4 && dt.byteorder() != '>' && (a.flags() & kInPlace) == kInPlace);
  // forcecast converts float64, byte-swapped or strided input into a new float32 C-contiguous
  // array; a float32 C-contiguous array comes back as itself (copied first if misaligned, which
  // only a view into raw bytes can be).
  in.array = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(aligned ? py::object(a) : a.attr("copy")());
  if (!in.array) throw py::error_already_set();
  in.points = {reinterpret_cast<const Eigen::Vector3f*>(in.array.data()), std::size_t(in.array.size() / 3)};
  require_valid_points(in.points, name);
  return in;
}

py::str field_name_str(const std::string& name) {
  PyObject* s = PyUnicode_DecodeUTF8(name.data(), py::ssize_t(name.size()), "surrogateescape");
  if (!s) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(s);
}

std::string field_name_bytes(const py::handle& name) {
  PyObject* b = PyUnicode_AsEncodedString(name.ptr(), "utf-8", "surrogateescape");
  if (!b) throw py::error_already_set();
  return std::string(py::reinterpret_steal<py::bytes>(b));
}

py::dict cloud_to_dict(PointCloud&& cloud) {
  py::dict fields;
  for (Field& f : cloud.fields) {
    std::vector<py::ssize_t> shape;
    if (cloud.organized())
      shape = {py::ssize_t(cloud.height), py::ssize_t(cloud.width)};
    else
      shape = {py::ssize_t(cloud.size())};
    if (f.spec.count > 1) shape.push_back(f.spec.count);
    const py::dtype dt = visit_scalar(f.spec, [](auto v) { return py::dtype::of<decltype(v)>(); });
    auto* owned = new std::vector<std::uint8_t>(std::move(f.bytes));
    py::capsule base(owned, [](void* p) { delete static_cast<std::vector<std::uint8_t>*>(p); });
    fields[field_name_str(f.spec.name)] = py::array(dt, shape, owned->data(), base);
  }
  py::dict out;
  out["fields"] = fields;
  out["width"] = cloud.width;
  out["height"] = cloud.height;
  out["viewpoint"] = py::array_t<double>(7, cloud.viewpoint.data());
  return out;
}

void register_input_error() {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

}  // namespace trussseg::python
