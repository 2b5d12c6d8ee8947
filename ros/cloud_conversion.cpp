#include "cloud_conversion.hpp"

#include <algorithm>
#include <cstring>

#include "trussseg/core/error.hpp"

namespace trussseg::ros_adapter {
namespace {

/// A message string (its allocator is MessageAllocator) as a std::string, for messages.
std::string str(const PointField::_name_type& s) { return std::string(s.begin(), s.end()); }

/// Bytes of one element of a PointField datatype; 0 for an unknown datatype.
int datatype_size(std::uint8_t datatype) {
  switch (datatype) {
    case PointField::INT8:
    case PointField::UINT8: return 1;
    case PointField::INT16:
    case PointField::UINT16: return 2;
    case PointField::INT32:
    case PointField::UINT32:
    case PointField::FLOAT32: return 4;
    case PointField::FLOAT64: return 8;
    default: return 0;
  }
}

/// Checks the layout against the data: every check the readers below rely on is here, so they can
/// index the bytes without bounds checks.
void check_layout(const Cloud2& msg) {
  if (msg.is_bigendian) throw InputError("big-endian data is not supported");
  const std::uint64_t width = msg.width, height = msg.height;
  if (width * height == 0) return;
  if (msg.point_step == 0) throw InputError("point_step is 0");
  for (const auto& f : msg.fields) {
    const int size = datatype_size(f.datatype);
    if (size == 0) throw InputError("field '" + str(f.name) + "' has unknown datatype " + std::to_string(f.datatype));
    if (std::uint64_t(f.offset) + std::uint64_t(size) * std::max<std::uint32_t>(f.count, 1) > msg.point_step)
      throw InputError("field '" + str(f.name) + "' (offset " + std::to_string(f.offset) + ") ends beyond point_step " +
                       std::to_string(msg.point_step));
  }
  if (std::uint64_t(msg.row_step) < width * msg.point_step)
    throw InputError("row_step " + std::to_string(msg.row_step) + " is less than width * point_step = " +
                     std::to_string(width * msg.point_step));
  if (msg.data.size() < height * msg.row_step)
    throw InputError("data has " + std::to_string(msg.data.size()) + " bytes, height * row_step needs " +
                     std::to_string(height * msg.row_step));
}

const PointField* find_field(const Cloud2& msg, const std::string& name) {
  for (const auto& f : msg.fields)
    if (f.name == name.c_str()) return &f;
  return nullptr;
}

/// Copies x, y and z of every point into the three arrays (width * height floats each, row-major),
/// in one pass over the data: a sensor's points are often 32-64 bytes, so three passes (one per
/// coordinate) would read the cloud three times.
void read_xyz(const Cloud2& msg, const PointField* (&f)[3], float* (&out)[3]) {
  std::size_t i = 0;
  for (std::uint32_t r = 0; r < msg.height; ++r) {
    const std::uint8_t* p = msg.data.data() + std::size_t(r) * msg.row_step;
    for (std::uint32_t c = 0; c < msg.width; ++c, ++i, p += msg.point_step) {
      for (int k = 0; k < 3; ++k) {
        if (f[k]->datatype == PointField::FLOAT32) {
          std::memcpy(out[k] + i, p + f[k]->offset, sizeof(float));
        } else {
          double v;
          std::memcpy(&v, p + f[k]->offset, sizeof v);
          out[k][i] = static_cast<float>(v);
        }
      }
    }
  }
}

/// Element 0 of field `f` of every point as a float, into `out` (width * height floats).
void read_scalar(const Cloud2& msg, const PointField& f, float* out) {
  std::size_t i = 0;
  for (std::uint32_t r = 0; r < msg.height; ++r) {
    const std::uint8_t* p = msg.data.data() + std::size_t(r) * msg.row_step + f.offset;
    for (std::uint32_t c = 0; c < msg.width; ++c, ++i, p += msg.point_step) {
      auto get = [&](auto v) {
        std::memcpy(&v, p, sizeof v);
        out[i] = static_cast<float>(v);
      };
      switch (f.datatype) {
        case PointField::INT8: get(std::int8_t{}); break;
        case PointField::UINT8: get(std::uint8_t{}); break;
        case PointField::INT16: get(std::int16_t{}); break;
        case PointField::UINT16: get(std::uint16_t{}); break;
        case PointField::INT32: get(std::int32_t{}); break;
        case PointField::UINT32: get(std::uint32_t{}); break;
        case PointField::FLOAT32: get(float{}); break;
        default: get(double{}); break;
      }
    }
  }
}

/// Calls f(point_index, point_bytes) for every point in row-major order.
template <typename F>
void for_each_point(const Cloud2& msg, F&& f) {
  // A cloud of no points may have no data (and rows of width 0): no row pointer into it at all.
  if (std::size_t(msg.width) * msg.height == 0) return;
  std::size_t i = 0;
  for (std::uint32_t r = 0; r < msg.height; ++r) {
    const std::uint8_t* p = msg.data.data() + std::size_t(r) * msg.row_step;
    for (std::uint32_t c = 0; c < msg.width; ++c, ++i, p += msg.point_step) f(i, p);
  }
}

void check_pred_size(const Cloud2& msg, std::span<const std::uint8_t> pred) {
  if (pred.size() != std::size_t(msg.width) * msg.height)
    throw InputError("pred has " + std::to_string(pred.size()) + " values for " +
                     std::to_string(std::size_t(msg.width) * msg.height) + " points");
}

/// The byte of each output point where field `name` (one element of `datatype`, `size` bytes) goes:
/// the input's own field of that name and type, written in place, else appended to the point. A
/// field of that name and another type is dropped from the layout; its bytes stay as padding.
std::int64_t place_field(CloudView& v, const char* name, std::uint8_t datatype, std::uint32_t size) {
  std::int64_t offset = -1;
  for (auto it = v.fields.begin(); it != v.fields.end();) {
    if (it->name != name) {
      ++it;
    } else if (offset < 0 && it->datatype == datatype && it->count == 1) {
      offset = it->offset;
      ++it;
    } else {
      it = v.fields.erase(it);
    }
  }
  if (offset >= 0) return offset;
  PointField f;
  f.name = name;
  f.offset = v.point_step;
  f.datatype = datatype;
  f.count = 1;
  v.fields.push_back(f);
  v.point_step += size;
  return f.offset;
}

}  // namespace

PointCloud xyz_from_ros(const Cloud2& msg, bool with_range) {
  check_layout(msg);
  PointCloud cloud;
  cloud.width = msg.width;
  cloud.height = msg.height;
  const std::size_t n = cloud.size();
  const PointField* f[3];
  float* out[3];
  const char* names[3] = {"x", "y", "z"};
  cloud.fields.reserve(3);
  for (int k = 0; k < 3; ++k) {
    f[k] = find_field(msg, names[k]);
    if (!f[k]) throw InputError(std::string("no '") + names[k] + "' field");
    if (f[k]->datatype != PointField::FLOAT32 && f[k]->datatype != PointField::FLOAT64)
      throw InputError(std::string("field '") + names[k] + "' is not FLOAT32 or FLOAT64");
    Field& field = cloud.add_field({names[k], ScalarKind::Float, 4, 1});
    field.bytes.resize(n * sizeof(float));
    out[k] = reinterpret_cast<float*>(field.bytes.data());
  }
  if (n) read_xyz(msg, f, out);
  const PointField* range = with_range ? find_field(msg, "range") : nullptr;
  if (range) {
    Field& field = cloud.add_field({"range", ScalarKind::Float, 4, 1});
    field.bytes.resize(n * sizeof(float));
    if (n) read_scalar(msg, *range, reinterpret_cast<float*>(field.bytes.data()));
  }
  return cloud;
}

namespace {

// The loop of CloudView::write_points, with the score's copy compiled in only where there is one:
// a test per point would cost the analytical method's outputs time for nothing.
template <bool kScore>
void write_view(const CloudView& v, std::uint8_t* out) {
  const std::uint32_t in_step = v.input->point_step;
  for_each_point(*v.input, [&](std::size_t i, const std::uint8_t* p) {
    if (v.selected_only && !v.pred[i]) return;
    std::memcpy(out, p, in_step);
    if (v.pred_offset >= 0) out[v.pred_offset] = v.pred[i];
    if constexpr (kScore) std::memcpy(out + v.score_offset, &v.score[i], sizeof(float));
    out += v.point_step;
  });
}

}  // namespace

PointCloud from_ros(const Cloud2& msg) {
  check_layout(msg);
  PointCloud cloud;
  cloud.width = msg.width;
  cloud.height = msg.height;
  std::vector<const PointField*> in;
  for (const auto& f : msg.fields) {
    if (f.name.empty()) continue;
    const std::string name = str(f.name);
    if (cloud.has(name)) throw InputError("field '" + name + "' given twice");
    const bool is_float = f.datatype == PointField::FLOAT32 || f.datatype == PointField::FLOAT64;
    const bool is_signed = f.datatype == PointField::INT8 || f.datatype == PointField::INT16 ||
                           f.datatype == PointField::INT32;
    const FieldSpec spec{name, is_float ? ScalarKind::Float : is_signed ? ScalarKind::Int : ScalarKind::Uint,
                         datatype_size(f.datatype), int(std::max<std::uint32_t>(f.count, 1))};
    cloud.add_field(spec).bytes.resize(cloud.size() * std::size_t(spec.bytes_per_point()));
    in.push_back(&f);
  }
  for (std::size_t k = 0; k < in.size(); ++k) {
    const std::size_t bytes = std::size_t(cloud.fields[k].spec.bytes_per_point());
    std::uint8_t* out = cloud.fields[k].bytes.data();
    for_each_point(msg, [&](std::size_t i, const std::uint8_t* p) { std::memcpy(out + i * bytes, p + in[k]->offset, bytes); });
  }
  return cloud;
}

void CloudView::write_points(std::uint8_t* out) const {
  if (score_offset >= 0) write_view<true>(*this, out);
  else write_view<false>(*this, out);
}

CloudView with_pred(const Cloud2& msg, std::span<const std::uint8_t> pred, std::span<const float> score) {
  check_layout(msg);
  check_pred_size(msg, pred);
  if (!score.empty() && score.size() != pred.size())
    throw InputError("score has " + std::to_string(score.size()) + " values for " + std::to_string(pred.size()) +
                     " points");
  CloudView v;
  v.input = &msg;
  v.pred = pred;
  v.width = msg.width;
  v.height = msg.height;
  v.fields = msg.fields;
  v.point_step = msg.point_step;
  v.pred_offset = place_field(v, "pred", PointField::UINT8, 1);
  if (!score.empty()) {
    v.score = score;
    v.score_offset = place_field(v, "score", PointField::FLOAT32, 4);
  }
  return v;
}

CloudView select_points(const Cloud2& msg, std::span<const std::uint8_t> pred) {
  check_layout(msg);
  check_pred_size(msg, pred);
  CloudView v;
  v.input = &msg;
  v.pred = pred;
  v.fields = msg.fields;
  v.height = 1;
  v.width = static_cast<std::uint32_t>(pred.size() - std::size_t(std::count(pred.begin(), pred.end(), std::uint8_t{0})));
  v.point_step = msg.point_step;
  v.selected_only = true;
  return v;
}

Cloud2 to_message(const CloudView& v) {
  Cloud2 out;
  out.header = v.input->header;
  out.height = v.height;
  out.width = v.width;
  out.fields = v.fields;
  out.is_bigendian = false;
  out.point_step = v.point_step;
  out.row_step = v.point_step * v.width;
  out.data.resize(v.data_size());
  v.write_points(out.data.data());
  out.is_dense = v.input->is_dense;
  return out;
}

Cloud2 to_ros(const PointCloud& cloud, const std::string& frame_id) {
  Cloud2 out;
  out.header.frame_id = frame_id.c_str();
  out.width = cloud.width;
  out.height = cloud.height;
  out.is_bigendian = false;
  std::uint32_t offset = 0;
  for (const Field& f : cloud.fields) {
    PointField pf;
    pf.name = f.spec.name.c_str();
    pf.offset = offset;
    pf.count = static_cast<std::uint32_t>(f.spec.count);
    switch (f.spec.kind) {
      case ScalarKind::Int:
        pf.datatype = f.spec.size == 1 ? PointField::INT8 : f.spec.size == 2 ? PointField::INT16
                      : f.spec.size == 4 ? PointField::INT32 : 0;
        break;
      case ScalarKind::Uint:
        pf.datatype = f.spec.size == 1 ? PointField::UINT8 : f.spec.size == 2 ? PointField::UINT16
                      : f.spec.size == 4 ? PointField::UINT32 : 0;
        break;
      case ScalarKind::Float: pf.datatype = f.spec.size == 8 ? PointField::FLOAT64 : PointField::FLOAT32; break;
    }
    if (pf.datatype == 0)
      throw InputError("field '" + f.spec.name + "': PointCloud2 has no " + std::to_string(8 * f.spec.size) +
                       "-bit integers");
    out.fields.push_back(pf);
    offset += static_cast<std::uint32_t>(f.spec.bytes_per_point());
  }
  const std::size_t n = cloud.size();
  out.point_step = offset;
  out.row_step = offset * cloud.width;
  out.data.resize(n * offset);
  std::uint32_t field_offset = 0;
  for (const Field& f : cloud.fields) {
    const std::size_t bytes = static_cast<std::size_t>(f.spec.bytes_per_point());
    for (std::size_t i = 0; i < n; ++i)
      std::memcpy(out.data.data() + i * offset + field_offset, f.bytes.data() + i * bytes, bytes);
    field_offset += static_cast<std::uint32_t>(bytes);
  }
  bool dense = true;
  if (cloud.has("x") && cloud.has("y") && cloud.has("z"))
    for (const auto& p : cloud.positions()) dense = dense && is_valid(p);
  out.is_dense = dense;
  return out;
}

}  // namespace trussseg::ros_adapter
