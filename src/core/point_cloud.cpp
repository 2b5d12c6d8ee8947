#include "trussseg/core/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "trussseg/core/error.hpp"

namespace trussseg {
namespace {

template <typename T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

template <typename T>
void store(std::uint8_t* p, double v) {
  T out;
  if constexpr (std::is_floating_point_v<T>) {
    out = static_cast<T>(v);
  } else {
    if (std::isnan(v)) v = 0;
    const double lo = static_cast<double>(std::numeric_limits<T>::lowest());
    const double hi = static_cast<double>(std::numeric_limits<T>::max());
    out = v <= lo ? std::numeric_limits<T>::lowest()
                  : (v >= hi ? std::numeric_limits<T>::max() : static_cast<T>(std::llround(v)));
  }
  std::memcpy(p, &out, sizeof(T));
}

}  // namespace

double Field::get(std::size_t i, int c) const {
  const std::uint8_t* p = bytes.data() + i * spec.bytes_per_point() + std::size_t(c) * spec.size;
  return visit_scalar(spec, [&](auto t) { return static_cast<double>(load<decltype(t)>(p)); });
}

void Field::set(std::size_t i, double v, int c) {
  std::uint8_t* p = bytes.data() + i * spec.bytes_per_point() + std::size_t(c) * spec.size;
  visit_scalar(spec, [&](auto t) { store<decltype(t)>(p, v); });
}

const Field* PointCloud::find(std::string_view name) const {
  for (const auto& f : fields)
    if (f.spec.name == name) return &f;
  return nullptr;
}

Field* PointCloud::find(std::string_view name) {
  for (auto& f : fields)
    if (f.spec.name == name) return &f;
  return nullptr;
}

Field& PointCloud::add_field(const FieldSpec& spec) {
  Field* f = find(spec.name);
  if (!f) {
    fields.push_back(Field{spec, {}});
    f = &fields.back();
  }
  f->spec = spec;
  f->bytes.assign(size() * spec.bytes_per_point(), 0);
  return *f;
}

std::vector<Eigen::Vector3f> PointCloud::positions() const {
  const Field* fx = find("x");
  const Field* fy = find("y");
  const Field* fz = find("z");
  if (!fx || !fy || !fz) throw InputError("cloud has no x, y and z fields");
  std::vector<Eigen::Vector3f> out(size());
  const bool fast = fx->spec.kind == ScalarKind::Float && fx->spec.size == 4 && fy->spec == FieldSpec{"y", ScalarKind::Float, 4, fx->spec.count} &&
                    fz->spec == FieldSpec{"z", ScalarKind::Float, 4, fx->spec.count};
  // The common case (F4 x, y, z) is a plain strided copy; every scan a CLI command segments or
  // scores goes through here, inside the timed segmentation of `evaluate`.
  if (fast) {
    const std::size_t stride = fx->spec.bytes_per_point();
    const std::uint8_t *px = fx->bytes.data(), *py = fy->bytes.data(), *pz = fz->bytes.data();
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = {load<float>(px + i * stride), load<float>(py + i * stride), load<float>(pz + i * stride)};
    return out;
  }
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {float(fx->get(i)), float(fy->get(i)), float(fz->get(i))};
  return out;
}

void PointCloud::set_positions(std::span<const Eigen::Vector3f> points) {
  for (int axis = 0; axis < 3; ++axis) {
    const char* name = axis == 0 ? "x" : (axis == 1 ? "y" : "z");
    Field* f = find(name);
    if (!f) f = &add_field({name, ScalarKind::Float, 4, 1});
    for (std::size_t i = 0; i < points.size() && i < size(); ++i) f->set(i, points[i][axis]);
  }
}

std::vector<float> PointCloud::scalar(std::string_view name) const {
  const Field* f = find(name);
  if (!f) throw InputError("cloud has no field '" + std::string(name) + "'");
  std::vector<float> out(size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = float(f->get(i));
  return out;
}

void PointCloud::set_scalar(const FieldSpec& spec, std::span<const float> values) {
  Field& f = add_field(spec);
  for (std::size_t i = 0; i < values.size() && i < size(); ++i) f.set(i, values[i]);
}

PointCloud make_xyz_cloud(std::span<const Eigen::Vector3f> points, std::uint32_t width, std::uint32_t height) {
  PointCloud c;
  if (width == 0) {
    c.width = static_cast<std::uint32_t>(points.size());
    c.height = 1;
  } else {
    c.width = width;
    c.height = height;
  }
  if (c.size() != points.size()) throw InputError("organized layout does not match the point count");
  c.set_positions(points);
  return c;
}

std::vector<std::int8_t> structure_truth(const PointCloud& cloud, std::string_view label_field) {
  const Field* lf = cloud.find(label_field);
  if (!lf) throw InputError("cloud has no label field '" + std::string(label_field) + "'");
  if (lf->spec.count != 1)
    throw InputError("label field '" + std::string(label_field) + "' has COUNT " + std::to_string(lf->spec.count) +
                     " (a label needs one value per point)");
  const auto pts = cloud.positions();
  std::vector<std::int8_t> out(cloud.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!is_valid(pts[i])) {
      out[i] = -1;
      continue;
    }
    const double v = lf->get(i);
    out[i] = (v > 0) ? 1 : 0;
  }
  return out;
}

}  // namespace trussseg
