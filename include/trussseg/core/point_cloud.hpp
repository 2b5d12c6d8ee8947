#pragma once
// The point cloud as stored in a file: any set of typed fields, organized or not.
// Algorithms take plain spans of Eigen points; this type exists so that every field of an input
// survives a read-modify-write round trip byte for byte.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace trussseg {

/// Storage type of one field, as in the PCD header: TYPE I/U/F and SIZE 1/2/4/8.
enum class ScalarKind : char { Int = 'I', Uint = 'U', Float = 'F' };

struct FieldSpec {
  std::string name;
  ScalarKind kind = ScalarKind::Float;
  int size = 4;   ///< bytes per element: 1, 2, 4 or 8 (F only 4 or 8)
  int count = 1;  ///< elements per point, >= 1
  int bytes_per_point() const { return size * count; }
  bool operator==(const FieldSpec&) const = default;
};

/// Whether TYPE `kind` with SIZE `size` is a type visit_scalar() maps (F4, F8, I and U of 1, 2, 4
/// or 8 bytes): the one rule the readers check and the writers require.
constexpr bool is_scalar_type(ScalarKind kind, std::uint64_t size) {
  return kind == ScalarKind::Float ? (size == 4 || size == 8) : (size == 1 || size == 2 || size == 4 || size == 8);
}

/// Calls f(T{}) with a value of the C++ type that stores the spec's elements (float, double,
/// std::int8_t ... std::uint64_t): the one place that maps TYPE/SIZE to a type, for every
/// reader, writer and accessor. A spec that passed the readers' checks always maps; an unchecked
/// size falls to the 8-byte type of its kind.
template <typename F>
decltype(auto) visit_scalar(const FieldSpec& spec, F&& f) {
  switch (spec.kind) {
    case ScalarKind::Int:
      switch (spec.size) {
        case 1: return f(std::int8_t{});
        case 2: return f(std::int16_t{});
        case 4: return f(std::int32_t{});
        default: return f(std::int64_t{});
      }
    case ScalarKind::Uint:
      switch (spec.size) {
        case 1: return f(std::uint8_t{});
        case 2: return f(std::uint16_t{});
        case 4: return f(std::uint32_t{});
        default: return f(std::uint64_t{});
      }
    case ScalarKind::Float: break;
  }
  return spec.size == 8 ? f(double{}) : f(float{});
}

/// One field's values for every point, point-major, in the machine's (little-endian) byte order.
struct Field {
  FieldSpec spec;
  std::vector<std::uint8_t> bytes;  ///< size() == point count * spec.bytes_per_point()

  /// Element `c` of point `i` converted to double (exact for every type but 64-bit integers > 2^53).
  double get(std::size_t i, int c = 0) const;
  /// Stores `v` into element `c` of point `i`, converted to the field's type (saturating for integers).
  void set(std::size_t i, double v, int c = 0);
};

/// A cloud with PCD semantics: WIDTH x HEIGHT points (HEIGHT > 1 = organized, row-major),
/// the VIEWPOINT (tx ty tz qw qx qy qz) and the fields in file order.
struct PointCloud {
  std::uint32_t width = 0;
  std::uint32_t height = 1;
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};
  std::vector<Field> fields;

  std::size_t size() const { return std::size_t(width) * height; }
  bool empty() const { return size() == 0; }
  bool organized() const { return height > 1; }

  const Field* find(std::string_view name) const;
  Field* find(std::string_view name);
  bool has(std::string_view name) const { return find(name) != nullptr; }

  /// Adds a field filled with zeros (or replaces the spec and zeroes it if the name exists).
  Field& add_field(const FieldSpec& spec);

  /// x, y, z of every point as floats; NaN stays NaN. Throws InputError if x, y or z is missing.
  std::vector<Eigen::Vector3f> positions() const;
  /// Writes positions into existing x, y, z fields (adds them as F4 if missing).
  void set_positions(std::span<const Eigen::Vector3f> points);
  /// Element 0 of a scalar field for every point, as floats.
  std::vector<float> scalar(std::string_view name) const;
  /// Sets (adding if needed) a scalar field from floats, converting to `spec`'s type.
  void set_scalar(const FieldSpec& spec, std::span<const float> values);
};

/// Builds a cloud with fields x y z (F4) from points; width = points.size(), height = 1,
/// or the given organized layout (width * height must equal points.size()).
PointCloud make_xyz_cloud(std::span<const Eigen::Vector3f> points, std::uint32_t width = 0,
                          std::uint32_t height = 1);

/// True if the point has a finite x, y and z (no-return rays are stored as NaN).
inline bool is_valid(const Eigen::Vector3f& p) { return p.allFinite(); }

/// Ground truth per point: 1 = structure (label > 0), 0 = background, -1 = ignored (NaN point).
/// Throws InputError naming `label_field` if the cloud lacks it.
std::vector<std::int8_t> structure_truth(const PointCloud& cloud, std::string_view label_field = "label");

}  // namespace trussseg
