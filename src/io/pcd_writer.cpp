// PCD writer: the header in PCL's own key order (PCL, Open3D and CloudCompare all read it).
#include <lzf.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <sstream>
#include <type_traits>
#include <unordered_set>
#include <string>
#include <vector>

#include "scalar_text.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/printable.hpp"
#include "trussseg/core/shortest_text.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/io/pcd.hpp"

namespace trussseg {
namespace {

// Binary PCD data is the fields' bytes as stored, i.e. the machine order: PCL reads it as
// little-endian, the order of every platform this builds for.
static_assert(std::endian::native == std::endian::little, "the PCD writer writes little-endian data");

// What the reader requires (pcd_reader.cpp), so that every file written reads back.
void check_cloud(const PointCloud& cloud, const std::string& name) {
  if (cloud.fields.empty()) throw InputError(name + ": cloud has no fields to write");
  std::unordered_set<std::string> names;
  for (const auto& f : cloud.fields) {
    const auto& s = f.spec;
    const bool bad_char = std::any_of(s.name.begin(), s.name.end(), [](char ch) {
      return static_cast<unsigned char>(ch) <= 0x20 || ch == 0x7f;
    });
    if (s.name.empty() || bad_char)
      throw InputError(name + ": field name '" + printable(s.name) + "' is empty or contains whitespace or control characters");
    if (!is_scalar_type(s.kind, std::uint64_t(s.size)) || s.count < 1) throw InputError(name + ": field '" + s.name + "' has an invalid type, size or count");
    if (s.name != "_" && !names.insert(s.name).second) throw InputError(name + ": field '" + s.name + "' appears twice");
    if (s.count != 1 && (s.name == "x" || s.name == "y" || s.name == "z"))
      throw InputError(name + ": field '" + s.name + "' has COUNT " + std::to_string(s.count) + " (x, y and z need one value per point)");
    if (f.bytes.size() != cloud.size() * std::size_t(s.bytes_per_point()))
      throw InputError(name + ": field '" + s.name + "' holds " + std::to_string(f.bytes.size()) + " bytes, not " +
                       std::to_string(cloud.size()) + " points of " + std::to_string(s.bytes_per_point()));
  }
  for (const char* axis : {"x", "y", "z"})
    if (!names.count(axis)) throw InputError(name + ": no '" + axis + "' field (x, y and z are required)");
}

std::string header(const PointCloud& cloud, PcdEncoding encoding) {
  std::string h = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& f : cloud.fields) {
    h += ' ';
    h += f.spec.name;
  }
  h += "\nSIZE";
  for (const auto& f : cloud.fields) {
    h += ' ';
    h += std::to_string(f.spec.size);
  }
  h += "\nTYPE";
  for (const auto& f : cloud.fields) {
    h += ' ';
    h += char(f.spec.kind);
  }
  h += "\nCOUNT";
  for (const auto& f : cloud.fields) {
    h += ' ';
    h += std::to_string(f.spec.count);
  }
  h += "\nWIDTH " + std::to_string(cloud.width) + "\nHEIGHT " + std::to_string(cloud.height) + "\nVIEWPOINT";
  for (double v : cloud.viewpoint) {
    h += ' ';
    append_shortest(h, v);
  }
  h += "\nPOINTS " + std::to_string(cloud.size()) + "\nDATA " + to_string(encoding) + "\n";
  return h;
}


void write_ascii(std::ostream& os, const PointCloud& cloud) {
  std::string buf;
  const std::size_t n = cloud.size();
  for (std::size_t i = 0; i < n; ++i) {
    bool first = true;
    for (const auto& f : cloud.fields) {
      const std::uint8_t* p = f.bytes.data() + i * std::size_t(f.spec.bytes_per_point());
      for (int c = 0; c < f.spec.count; ++c) {
        if (!first) buf += ' ';
        first = false;
        detail::append_scalar_text(buf, f.spec, p + std::size_t(c) * f.spec.size);
      }
    }
    buf += '\n';
    if (buf.size() > (1u << 20)) {
      os.write(buf.data(), std::streamsize(buf.size()));
      buf.clear();
    }
  }
  os.write(buf.data(), std::streamsize(buf.size()));
}

std::size_t point_bytes(const PointCloud& cloud) {
  std::size_t point_size = 0;
  for (const auto& f : cloud.fields) point_size += std::size_t(f.spec.bytes_per_point());
  return point_size;
}

// Points [b, e) interleaved (point-major, fields in file order) into dst. The copy of one element
// has a size known at compile time for the common sizes, so that it is a move, not a call to memcpy
// per element (a scan of 131 k points and 5 fields made 655 k calls).
void interleave(const PointCloud& cloud, std::size_t b, std::size_t e, std::size_t point_size, std::uint8_t* dst) {
  std::size_t offset = 0;
  for (const auto& f : cloud.fields) {
    const std::size_t bpp = std::size_t(f.spec.bytes_per_point());
    auto copy = [&]<std::size_t kSize>(std::integral_constant<std::size_t, kSize>) {
      const std::size_t size = kSize ? kSize : bpp;
      const std::uint8_t* src = f.bytes.data() + b * size;
      std::uint8_t* out = dst + offset;
      for (std::size_t i = b; i < e; ++i, src += size, out += point_size) std::memcpy(out, src, size);
    };
    switch (bpp) {
      case 1: copy(std::integral_constant<std::size_t, 1>{}); break;
      case 2: copy(std::integral_constant<std::size_t, 2>{}); break;
      case 4: copy(std::integral_constant<std::size_t, 4>{}); break;
      case 8: copy(std::integral_constant<std::size_t, 8>{}); break;
      default: copy(std::integral_constant<std::size_t, 0>{}); break;
    }
    offset += bpp;
  }
}

// Streamed in chunks of about 1 MiB, so that writing a large cloud costs no second copy of it.
void write_binary(std::ostream& os, const PointCloud& cloud) {
  const std::size_t point_size = point_bytes(cloud);
  const std::size_t n = cloud.size();
  const std::size_t chunk = std::max<std::size_t>(1, (std::size_t(1) << 20) / point_size);
  std::vector<std::uint8_t> buf;
  for (std::size_t b = 0; b < n; b += chunk) {
    const std::size_t e = std::min(n, b + chunk);
    buf.resize((e - b) * point_size);
    interleave(cloud, b, e, point_size, buf.data());
    os.write(reinterpret_cast<const char*>(buf.data()), std::streamsize(buf.size()));
  }
}

void write_compressed(std::ostream& os, const PointCloud& cloud, const std::string& name) {
  std::size_t total = 0;
  for (const auto& f : cloud.fields) total += f.bytes.size();
  if (total > std::numeric_limits<std::uint32_t>::max())
    throw InputError(name + ": cloud too large for binary_compressed (over 4 GiB); use binary");
  std::vector<std::uint8_t> soa;
  soa.reserve(total);
  for (const auto& f : cloud.fields) soa.insert(soa.end(), f.bytes.begin(), f.bytes.end());
  std::uint32_t compressed = 0;
  std::vector<std::uint8_t> out;
  if (total > 0) {
    // LZF's worst case expansion is about 1/32 of the input plus a byte.
    out.resize(total + total / 16 + 64);
    compressed = lzf_compress(soa.data(), unsigned(total), out.data(), unsigned(out.size()));
    if (compressed == 0) throw InputError(name + ": LZF compression failed");
  }
  const std::uint32_t uncompressed = static_cast<std::uint32_t>(total);
  os.write(reinterpret_cast<const char*>(&compressed), 4);
  os.write(reinterpret_cast<const char*>(&uncompressed), 4);
  os.write(reinterpret_cast<const char*>(out.data()), std::streamsize(compressed));
}

}  // namespace

PcdEncoding parse_pcd_encoding(const std::string& name) {
  if (name == "ascii") return PcdEncoding::Ascii;
  if (name == "binary") return PcdEncoding::Binary;
  if (name == "binary_compressed") return PcdEncoding::BinaryCompressed;
  throw InputError("unknown PCD encoding '" + name + "' (expected ascii, binary or binary_compressed)");
}

const char* to_string(PcdEncoding e) {
  switch (e) {
    case PcdEncoding::Ascii: return "ascii";
    case PcdEncoding::Binary: return "binary";
    case PcdEncoding::BinaryCompressed: return "binary_compressed";
  }
  return "binary";
}

std::vector<std::uint8_t> encode_pcd(const PointCloud& cloud, PcdEncoding encoding, const std::string& name) {
  check_cloud(cloud, name);
  const std::string h = header(cloud, encoding);
  std::vector<std::uint8_t> out;
  if (encoding == PcdEncoding::Binary) {
    // Straight into the file's buffer: no stream, no chunks.
    const std::size_t point_size = point_bytes(cloud);
    out.resize(h.size() + cloud.size() * point_size);
    std::memcpy(out.data(), h.data(), h.size());
    interleave(cloud, 0, cloud.size(), point_size, out.data() + h.size());
    return out;
  }
  std::ostringstream os;
  os.write(h.data(), std::streamsize(h.size()));
  if (encoding == PcdEncoding::Ascii) write_ascii(os, cloud);
  else write_compressed(os, cloud, name);
  const std::string s = std::move(os).str();
  out.assign(s.begin(), s.end());
  return out;
}

void write_pcd(const PointCloud& cloud, const std::filesystem::path& path, PcdEncoding encoding) {
  const std::string name = path.string();
  check_cloud(cloud, name);
  write_file_atomically(path, [&](std::ostream& os) {
    const std::string h = header(cloud, encoding);
    os.write(h.data(), std::streamsize(h.size()));
    switch (encoding) {
      case PcdEncoding::Ascii: write_ascii(os, cloud); break;
      case PcdEncoding::Binary: write_binary(os, cloud); break;
      case PcdEncoding::BinaryCompressed: write_compressed(os, cloud, name); break;
    }
  });
}

}  // namespace trussseg
