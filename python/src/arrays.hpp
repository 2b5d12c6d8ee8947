#pragma once
// numpy <-> core conversions shared by the binding's files. No copies where the layout allows:
// vectors the core returns are moved into the arrays that Python receives, and float32 C-contiguous
// point arrays are read in place.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "trussseg/core/point_cloud.hpp"

namespace trussseg::python {

namespace py = pybind11;

/// An array that owns `values` without copying them: the vector moves into the array's base object.
template <typename T>
py::array_t<T> to_numpy(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule base(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(std::move(shape), owned->data(), base);
}

/// The same for a vector of fixed-size Eigen vectors (packed: Vector3f is 3 floats, no padding),
/// seen as an (N, D) array of their scalars.
template <typename Vec>
py::array_t<typename Vec::Scalar> to_numpy_rows(std::vector<Vec>&& values) {
  using T = typename Vec::Scalar;
  static_assert(sizeof(Vec) == Vec::SizeAtCompileTime * sizeof(T), "rows must be packed");
  auto* owned = new std::vector<Vec>(std::move(values));
  py::capsule base(owned, [](void* p) { delete static_cast<std::vector<Vec>*>(p); });
  const std::vector<py::ssize_t> shape{py::ssize_t(owned->size()), py::ssize_t(Vec::SizeAtCompileTime)};
  return py::array_t<T>(shape, reinterpret_cast<const T*>(owned->data()), base);
}

/// Points given as an (N, 3) or (H, W, 3) float32/float64 array; NaN = no return.
struct PointsInput {
  /// What `points` reads: the caller's own array when it is float32, C-contiguous and aligned
  /// (no copy), else a float32 C-contiguous copy (float64 input, strided views).
  py::array_t<float> array;
  std::span<const Eigen::Vector3f> points;
  int width = 0, height = 0;               ///< the organized layout of (H, W, 3) input with H > 1, else 0
  std::vector<py::ssize_t> leading_shape;  ///< (N,) or (H, W): the shape of a per-point result
  bool copied = false;
};

/// Throws InputError ("NAME: ...", a ValueError in Python) for anything but a non-empty float32/float64
/// array of shape (N, 3) or (H, W, 3) with at least one finite point.
PointsInput points_input(const py::handle& obj, const std::string& name);

/// A field name between PCD bytes and Python str: UTF-8, with the bytes that are not UTF-8 as lone
/// surrogates (Python's "surrogateescape", as os.fsdecode does), so every name read writes back.
py::str field_name_str(const std::string& name);
std::string field_name_bytes(const py::handle& name);

/// The Python form of a cloud: {"fields": {name: array}, "width", "height", "viewpoint"}. Each field's
/// bytes move into its array (no copy); organized clouds give (H, W) arrays, others (N,); a field
/// with COUNT > 1 gets a trailing axis of that length.
py::dict cloud_to_dict(PointCloud&& cloud);

}  // namespace trussseg::python
