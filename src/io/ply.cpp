// PLY writer for viewing clouds in CloudCompare and MeshLab.
// Mapping of PCD fields to PLY vertex properties:
//   I1 char, U1 uchar, I2 short, U2 ushort, I4 int, U4 uint, F4 float, F8 double;
//   I8 and U8 become double, because standard PLY has no 64-bit integers and common viewers reject
//   the non-standard int64 (exact up to 2^53, far beyond any label or ring index);
//   a field with COUNT n > 1 becomes n properties NAME_0 ... NAME_{n-1}.
#include "trussseg/io/ply.hpp"

#include <bit>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "scalar_text.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/io/atomic_file.hpp"

namespace trussseg {
namespace {

// binary_little_endian: the fields' bytes are written as stored, in the machine order.
static_assert(std::endian::native == std::endian::little, "the PLY writer writes binary_little_endian");

const char* ply_type(const FieldSpec& s) {
  return visit_scalar(s, [](auto t) -> const char* {
    using T = decltype(t);
    if constexpr (sizeof(T) == 8) return "double";  // F8, and the widened I8 and U8
    else if constexpr (std::is_floating_point_v<T>) return "float";
    else if constexpr (std::is_signed_v<T>) return sizeof(T) == 1 ? "char" : sizeof(T) == 2 ? "short" : "int";
    else return sizeof(T) == 1 ? "uchar" : sizeof(T) == 2 ? "ushort" : "uint";
  });
}

bool widened(const FieldSpec& s) { return s.kind != ScalarKind::Float && s.size == 8; }


}  // namespace

void write_ply(const PointCloud& cloud, const std::filesystem::path& path, bool binary) {
  const std::string name = path.string();
  for (const auto& f : cloud.fields)
    if (f.bytes.size() != cloud.size() * std::size_t(f.spec.bytes_per_point()))
      throw InputError(name + ": field '" + f.spec.name + "' does not hold one value per point");
  std::vector<Eigen::Vector3f> pts;
  try {
    pts = cloud.positions();
  } catch (const InputError& e) {
    throw InputError(name + ": " + e.what());
  }
  std::vector<std::size_t> keep;
  keep.reserve(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (is_valid(pts[i])) keep.push_back(i);

  std::string header = "ply\nformat ";
  header += binary ? "binary_little_endian" : "ascii";
  header += " 1.0\ncomment written by trussseg\nelement vertex ";
  header += std::to_string(keep.size());
  header += '\n';
  for (const auto& f : cloud.fields) {
    for (int c = 0; c < f.spec.count; ++c) {
      header += "property ";
      header += ply_type(f.spec);
      header += ' ';
      header += f.spec.name;
      if (f.spec.count > 1) {
        header += '_';
        header += std::to_string(c);
      }
      header += '\n';
    }
  }
  header += "end_header\n";

  write_file_atomically(path, [&](std::ostream& os) {
    os.write(header.data(), std::streamsize(header.size()));
    std::string buf;
    for (std::size_t i : keep) {
      bool first = true;
      for (const auto& f : cloud.fields) {
        const std::uint8_t* p = f.bytes.data() + i * std::size_t(f.spec.bytes_per_point());
        for (int c = 0; c < f.spec.count; ++c) {
          const std::uint8_t* e = p + std::size_t(c) * f.spec.size;
          if (binary) {
            if (widened(f.spec)) {
              const double v = f.get(i, c);
              buf.append(reinterpret_cast<const char*>(&v), 8);
            } else {
              buf.append(reinterpret_cast<const char*>(e), std::size_t(f.spec.size));
            }
          } else {
            if (!first) buf += ' ';
            detail::append_scalar_text(buf, f.spec, e);
          }
          first = false;
        }
      }
      if (!binary) buf += '\n';
      if (buf.size() > (1u << 20)) {
        os.write(buf.data(), std::streamsize(buf.size()));
        buf.clear();
      }
    }
    os.write(buf.data(), std::streamsize(buf.size()));
  });
}

}  // namespace trussseg
