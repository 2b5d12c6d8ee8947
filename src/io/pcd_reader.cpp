// PCD reader. The file is read whole and parsed from memory; every size the header declares is
// checked against the bytes actually present before anything is allocated from it, so a lying
// header costs an error message, never a huge allocation or an out-of-bounds read.
#include <lzf.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <unordered_set>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "trussseg/core/error.hpp"
#include "trussseg/core/printable.hpp"
#include "trussseg/io/read_file.hpp"
#include "trussseg/io/pcd.hpp"

namespace trussseg {
namespace {

// Binary PCD data is copied into the fields byte for byte: PCL writes the machine order, which
// is little-endian on every platform PCL and this project build for.
static_assert(std::endian::native == std::endian::little, "the PCD reader assumes little-endian data");

// A field whose bytes per point exceed this is certainly not a real file (PCL's largest common
// field, a 308-bin FPFH-like histogram of F4, is about 1.2 kB); it also keeps int arithmetic safe.
constexpr std::uint64_t kMaxFieldBytesPerPoint = std::uint64_t(1) << 24;
// Header bounds: real headers have lines of a few hundred bytes and a few dozen fields. Beyond
// these the file is not a point cloud, and parsing it would only cost time and memory.
constexpr std::size_t kMaxHeaderLine = 65536;
constexpr std::size_t kMaxFields = 4096;
// LZF encodes at most 264 output bytes per 3 input bytes, so real data never expands more than this.
constexpr std::uint64_t kMaxLzfRatio = 89;

class Parser {
 public:
  Parser(const std::uint8_t* data, std::size_t size, const std::string& name)
      : data_(data), size_(size), name_(name) {}

  // printable(): header lines of a file that is no PCD (a BOM, a PNG) must not reach a terminal raw.
  [[noreturn]] void fail(const std::string& what) const { throw InputError(printable(name_ + ": " + what)); }

  PointCloud parse(PcdFileInfo* info);

 private:
  struct Header {
    std::optional<std::string> version;
    std::vector<std::string> fields;
    std::vector<std::string> sizes, types, counts;
    bool has_sizes = false, has_types = false, has_counts = false;
    std::optional<std::uint64_t> width, height, points;
    std::optional<std::array<double, 7>> viewpoint;
    std::optional<PcdEncoding> encoding;
  };

  static std::vector<std::string_view> split(std::string_view line) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const std::size_t b = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > b) out.push_back(line.substr(b, i - b));
    }
    return out;
  }

  std::uint64_t parse_uint(std::string_view key, std::string_view tok) const {
    std::uint64_t v = 0;
    auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec != std::errc() || p != tok.data() + tok.size())
      fail(std::string(key) + ": '" + std::string(tok) + "' is not a non-negative integer");
    return v;
  }

  void parse_header(Header& h);
  void read_ascii(PointCloud& cloud, std::size_t begin) const;
  void read_binary(PointCloud& cloud, std::size_t begin, std::uint64_t point_size) const;
  void check_compressed_sizes(std::size_t begin, std::uint64_t n, std::uint64_t point_size) const;
  void read_compressed(PointCloud& cloud, std::size_t begin, std::uint64_t point_size) const;

  const std::uint8_t* data_;
  std::size_t size_;
  const std::string& name_;
  std::size_t pos_ = 0;  // first byte after the header once parse_header returned
};

// The signatures of the files most often given for a PCD by mistake (a mesh, a bag, a picture),
// so that the message names the kind of file instead of complaining about its first header line.
const char* other_format(const std::uint8_t* data, std::size_t size) {
  static constexpr std::pair<std::string_view, const char*> kSignatures[] = {
      {"ply\n", "a PLY file"},        {"ply\r\n", "a PLY file"},     {"\x89PNG", "a PNG image"},
      {"\xff\xd8\xff", "a JPEG image"}, {"#ROSBAG", "a rosbag"},       {"LASF", "a LAS point cloud"},
      {"\x1f\x8b", "a gzip file"},     {"PK\x03\x04", "a zip file"}, {"%YAML", "a YAML file"},
      {"\x93NUMPY", "a NumPy array"},  {"\xef\xbb\xbf", nullptr},  // a BOM: left to the header parser
  };
  const std::string_view head(reinterpret_cast<const char*>(data), std::min<std::size_t>(size, 8));
  for (const auto& [magic, what] : kSignatures)
    if (head.starts_with(magic)) return what;
  return nullptr;
}

void Parser::parse_header(Header& h) {
  if (const char* what = other_format(data_, size_)) fail(std::string(what) + ", not a PCD file");
  std::size_t line_no = 0;
  while (true) {
    if (pos_ >= size_) {
      if (line_no == 0) fail("empty file, not a PCD file");
      fail("truncated header: no DATA line");
    }
    const auto* begin = data_ + pos_;
    const auto* nl = static_cast<const std::uint8_t*>(std::memchr(begin, '\n', size_ - pos_));
    const std::size_t len = nl ? std::size_t(nl - begin) : size_ - pos_;
    if (len > kMaxHeaderLine)
      fail("header line " + std::to_string(line_no + 1) + " is longer than " + std::to_string(kMaxHeaderLine) +
           " bytes (not a PCD header)");
    std::string_view line(reinterpret_cast<const char*>(begin), len);
    pos_ += len + (nl ? 1 : 0);
    ++line_no;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
    // Control bytes (a stray CR, NUL) would end up inside field names that no writer can reproduce.
    for (const char ch : line)
      if ((static_cast<unsigned char>(ch) < 0x20 && ch != '\t') || ch == 0x7f)
        fail("header line " + std::to_string(line_no) + " contains a control character (not a PCD header)");
    const auto tok = split(line);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string key(tok[0]);
    const std::string where = "header line " + std::to_string(line_no) + " (" + key + ")";
    auto once = [&](bool seen) {
      if (seen) fail("header key " + key + " appears twice");
    };
    auto args = [&]() { return std::vector<std::string>(tok.begin() + 1, tok.end()); };
    auto single = [&]() -> std::string_view {
      if (tok.size() != 2) fail(key + " needs exactly one value");
      return tok[1];
    };
    if (key == "VERSION") {
      once(h.version.has_value());
      h.version = std::string(single());
    } else if (key == "FIELDS" || key == "COLUMNS") {
      once(!h.fields.empty());
      if (tok.size() < 2) fail("FIELDS line names no field");
      if (tok.size() - 1 > kMaxFields)
        fail("FIELDS names " + std::to_string(tok.size() - 1) + " fields, more than " + std::to_string(kMaxFields));
      h.fields = args();
    } else if (key == "SIZE") {
      once(h.has_sizes);
      h.has_sizes = true;
      if (tok.size() - 1 > kMaxFields) fail(key + " has more than " + std::to_string(kMaxFields) + " values");
      h.sizes = args();
    } else if (key == "TYPE") {
      once(h.has_types);
      h.has_types = true;
      if (tok.size() - 1 > kMaxFields) fail(key + " has more than " + std::to_string(kMaxFields) + " values");
      h.types = args();
    } else if (key == "COUNT") {
      once(h.has_counts);
      h.has_counts = true;
      if (tok.size() - 1 > kMaxFields) fail(key + " has more than " + std::to_string(kMaxFields) + " values");
      h.counts = args();
    } else if (key == "WIDTH") {
      once(h.width.has_value());
      h.width = parse_uint(key, single());
    } else if (key == "HEIGHT") {
      once(h.height.has_value());
      h.height = parse_uint(key, single());
    } else if (key == "POINTS") {
      once(h.points.has_value());
      h.points = parse_uint(key, single());
    } else if (key == "VIEWPOINT") {
      once(h.viewpoint.has_value());
      if (tok.size() != 8) fail("VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
      std::array<double, 7> vp{};
      for (int i = 0; i < 7; ++i) {
        const auto t = tok[i + 1];
        auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), vp[i]);
        if (ec != std::errc() || p != t.data() + t.size() || !std::isfinite(vp[i]))
          fail("VIEWPOINT: '" + std::string(t) + "' is not a finite number");
      }
      h.viewpoint = vp;
    } else if (key == "DATA") {
      const std::string enc(single());
      try {
        h.encoding = parse_pcd_encoding(enc);
      } catch (const InputError&) {
        fail("DATA '" + enc + "' is not ascii, binary or binary_compressed");
      }
      return;  // the data starts right after this line
    } else {
      fail(where + ": unknown header key");
    }
  }
}

PointCloud Parser::parse(PcdFileInfo* info) {
  Header h;
  parse_header(h);
  const std::size_t nf = h.fields.size();
  if (nf == 0) fail("missing FIELDS line");
  if (!h.has_sizes) fail("missing SIZE line");
  if (!h.has_types) fail("missing TYPE line");
  if (h.sizes.size() != nf) fail("SIZE has " + std::to_string(h.sizes.size()) + " values for " + std::to_string(nf) + " FIELDS");
  if (h.types.size() != nf) fail("TYPE has " + std::to_string(h.types.size()) + " values for " + std::to_string(nf) + " FIELDS");
  if (h.has_counts && h.counts.size() != nf)
    fail("COUNT has " + std::to_string(h.counts.size()) + " values for " + std::to_string(nf) + " FIELDS");
  if (!h.width) fail("missing WIDTH line");
  const std::uint64_t width = *h.width;
  const std::uint64_t height = h.height.value_or(1);
  if (width > std::numeric_limits<std::uint32_t>::max()) fail("WIDTH " + std::to_string(width) + " is too large");
  if (height > std::numeric_limits<std::uint32_t>::max()) fail("HEIGHT " + std::to_string(height) + " is too large");
  if (height == 0) fail("HEIGHT is 0 (unorganized clouds have HEIGHT 1)");
  const std::uint64_t n = width * height;  // both < 2^32: no overflow
  if (h.points && *h.points != n)
    fail("POINTS " + std::to_string(*h.points) + " does not equal WIDTH*HEIGHT = " + std::to_string(n));

  PointCloud cloud;
  cloud.width = static_cast<std::uint32_t>(width);
  cloud.height = static_cast<std::uint32_t>(height);
  if (h.viewpoint) cloud.viewpoint = *h.viewpoint;

  std::uint64_t point_size = 0;
  std::vector<FieldSpec> specs(nf);
  std::unordered_set<std::string> names;  // a hash set: a quadratic check took minutes on 200 k fields
  for (std::size_t i = 0; i < nf; ++i) {
    FieldSpec& s = specs[i];
    s.name = h.fields[i];
    const std::string& t = h.types[i];
    if (t == "F") s.kind = ScalarKind::Float;
    else if (t == "I") s.kind = ScalarKind::Int;
    else if (t == "U") s.kind = ScalarKind::Uint;
    else fail("field '" + s.name + "': unknown TYPE '" + t + "' (expected I, U or F)");
    const std::uint64_t size = parse_uint("SIZE", h.sizes[i]);
    if (!is_scalar_type(ScalarKind::Uint, size))  // the sizes of every kind
      fail("field '" + s.name + "': SIZE " + h.sizes[i] + " is not 1, 2, 4 or 8");
    if (!is_scalar_type(s.kind, size))
      fail("field '" + s.name + "': TYPE F needs SIZE 4 or 8, not " + h.sizes[i]);
    s.size = static_cast<int>(size);
    const std::uint64_t count = h.has_counts ? parse_uint("COUNT", h.counts[i]) : 1;
    if (count == 0) fail("field '" + s.name + "': COUNT is 0");
    if (count > kMaxFieldBytesPerPoint / size) fail("field '" + s.name + "': COUNT " + h.counts[i] + " is absurdly large");
    if (count != 1 && (s.name == "x" || s.name == "y" || s.name == "z"))
      fail("field '" + s.name + "' has COUNT " + h.counts[i] + " (x, y and z need one value per point)");
    s.count = static_cast<int>(count);
    point_size += count * size;
    if (s.name != "_" && !names.insert(s.name).second) fail("field '" + s.name + "' appears twice in FIELDS");
  }
  for (const char* axis : {"x", "y", "z"})
    if (std::none_of(specs.begin(), specs.end(), [&](const FieldSpec& s) { return s.name == axis; }))
      fail(std::string("no '") + axis + "' field (x, y and z are required)");

  // Sizes are checked against the data present before the fields are allocated.
  const std::size_t begin = pos_;
  const std::uint64_t available = size_ - begin;
  switch (*h.encoding) {
    case PcdEncoding::Binary:
      if (n > 0 && (point_size > available || n > available / point_size))
        fail("DATA binary is truncated: " + std::to_string(available) + " bytes for " + std::to_string(n) +
             " points of " + std::to_string(point_size) + " bytes");
      break;
    case PcdEncoding::Ascii: {
      std::uint64_t values = 0;
      for (const auto& s : specs) values += std::uint64_t(s.count);
      // Every value takes at least one character plus a separator (the last one may end the file).
      if (n > 0 && (values > available + 1 || n > (available + 1) / (2 * values)))
        fail("DATA ascii is truncated: " + std::to_string(available) + " bytes cannot hold " + std::to_string(n) +
             " points of " + std::to_string(values) + " values");
      break;
    }
    case PcdEncoding::BinaryCompressed: check_compressed_sizes(begin, n, point_size); break;
  }
  cloud.fields.reserve(nf);
  for (const auto& s : specs) {
    Field f;
    f.spec = s;
    f.bytes.assign(std::size_t(n) * std::size_t(s.bytes_per_point()), 0);
    cloud.fields.push_back(std::move(f));
  }
  switch (*h.encoding) {
    case PcdEncoding::Ascii: read_ascii(cloud, begin); break;
    case PcdEncoding::Binary: read_binary(cloud, begin, point_size); break;
    case PcdEncoding::BinaryCompressed: read_compressed(cloud, begin, point_size); break;
  }
  if (info) {
    info->version = h.version.value_or("");
    info->encoding = *h.encoding;
    info->header_bytes = begin;
  }
  return cloud;
}

void Parser::read_binary(PointCloud& cloud, std::size_t begin, std::uint64_t point_size) const {
  const std::size_t n = cloud.size();
  std::size_t offset = 0;
  for (auto& f : cloud.fields) {
    const std::size_t bpp = std::size_t(f.spec.bytes_per_point());
    const std::uint8_t* src = data_ + begin + offset;
    std::uint8_t* dst = f.bytes.data();
    for (std::size_t i = 0; i < n; ++i) std::memcpy(dst + i * bpp, src + i * point_size, bpp);
    offset += bpp;
  }
}

void Parser::check_compressed_sizes(std::size_t begin, std::uint64_t n, std::uint64_t point_size) const {
  const std::uint64_t available = size_ - begin;
  if (available < 8) fail("DATA binary_compressed is truncated: missing the two size words");
  std::uint32_t compressed = 0, uncompressed = 0;
  std::memcpy(&compressed, data_ + begin, 4);
  std::memcpy(&uncompressed, data_ + begin + 4, 4);
  if (n > std::numeric_limits<std::uint32_t>::max() / point_size)
    fail("DATA binary_compressed: POINTS*point size exceeds the format's 4 GiB limit");
  const std::uint64_t expected = n * point_size;
  if (uncompressed != expected)
    fail("DATA binary_compressed: uncompressed size " + std::to_string(uncompressed) +
         " does not equal POINTS*point size = " + std::to_string(expected));
  if (compressed > available - 8)
    fail("DATA binary_compressed is truncated: compressed size " + std::to_string(compressed) + " but only " +
         std::to_string(available - 8) + " bytes follow");
  if (expected == 0) return;
  if (compressed == 0) fail("DATA binary_compressed: compressed size is 0 for a non-empty cloud");
  if (expected > std::uint64_t(compressed) * kMaxLzfRatio)
    fail("DATA binary_compressed: uncompressed size " + std::to_string(uncompressed) + " is impossible for " +
         std::to_string(compressed) + " compressed bytes");
}

void Parser::read_compressed(PointCloud& cloud, std::size_t begin, std::uint64_t point_size) const {
  std::uint32_t compressed = 0;
  std::memcpy(&compressed, data_ + begin, 4);
  const std::uint64_t expected = std::uint64_t(cloud.size()) * point_size;
  if (expected == 0) return;
  std::vector<std::uint8_t> soa(expected);
  const unsigned got = lzf_decompress(data_ + begin + 8, compressed, soa.data(), static_cast<unsigned>(expected));
  if (got != expected) fail("DATA binary_compressed: LZF data is corrupt (decompression failed)");
  // The decompressed layout is field by field: exactly each field's own storage, in order.
  std::size_t offset = 0;
  for (auto& f : cloud.fields) {
    std::memcpy(f.bytes.data(), soa.data() + offset, f.bytes.size());
    offset += f.bytes.size();
  }
}

template <typename T>
void put(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

// Integers may be written as integral floats ("3.0") by some tools; accept those, exactly.
template <typename T>
bool parse_integer(std::string_view tok, std::uint8_t* out) {
  using Wide = std::conditional_t<std::is_signed_v<T>, std::int64_t, std::uint64_t>;
  Wide w = 0;
  auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), w);
  if (ec == std::errc() && p == tok.data() + tok.size()) {
    if (w < Wide(std::numeric_limits<T>::lowest()) || w > Wide(std::numeric_limits<T>::max())) return false;
    put<T>(out, static_cast<T>(w));
    return true;
  }
  double d = 0;
  auto [p2, ec2] = std::from_chars(tok.data(), tok.data() + tok.size(), d);
  if (ec2 != std::errc() || p2 != tok.data() + tok.size() || !std::isfinite(d) || d != std::floor(d)) return false;
  if (d < double(std::numeric_limits<T>::lowest()) || d > double(std::numeric_limits<T>::max())) return false;
  put<T>(out, static_cast<T>(d));
  return true;
}

template <typename T>
bool parse_float(std::string_view tok, std::uint8_t* out) {
  T v = 0;
  auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  if (p != tok.data() + tok.size()) return false;
  if (ec == std::errc::result_out_of_range) {
    // Valid number beyond the type's range: saturate to inf or flush to zero like strtod.
    std::string s(tok);
    v = static_cast<T>(std::strtod(s.c_str(), nullptr));
  } else if (ec != std::errc()) {
    return false;
  }
  put<T>(out, v);
  return true;
}

bool parse_value(const FieldSpec& s, std::string_view tok, std::uint8_t* out) {
  return visit_scalar(s, [&](auto t) {
    if constexpr (std::is_floating_point_v<decltype(t)>) return parse_float<decltype(t)>(tok, out);
    else return parse_integer<decltype(t)>(tok, out);
  });
}

void Parser::read_ascii(PointCloud& cloud, std::size_t begin) const {
  const char* p = reinterpret_cast<const char*>(data_ + begin);
  const char* end = reinterpret_cast<const char*>(data_ + size_);
  auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  auto next = [&]() -> std::string_view {
    while (p < end && is_space(*p)) ++p;
    const char* b = p;
    while (p < end && !is_space(*p)) ++p;
    return {b, std::size_t(p - b)};
  };
  const std::size_t n = cloud.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (auto& f : cloud.fields) {
      const int size = f.spec.size;
      std::uint8_t* dst = f.bytes.data() + i * std::size_t(f.spec.bytes_per_point());
      for (int c = 0; c < f.spec.count; ++c) {
        const auto tok = next();
        if (tok.empty())
          fail("DATA ascii is truncated: ends at point " + std::to_string(i) + " of " + std::to_string(n));
        if (!parse_value(f.spec, tok, dst + std::size_t(c) * size)) {
          std::string shown(tok.substr(0, 32));
          for (char& ch : shown)
            if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) > 0x7e) ch = '?';
          fail("DATA ascii: '" + shown + "' is not a valid " + std::string(1, char(f.spec.kind)) +
               std::to_string(size) + " value (field '" + f.spec.name + "', point " + std::to_string(i) + ")");
        }
      }
    }
  }
  if (!next().empty()) fail("DATA ascii has more values than POINTS declares");
}

}  // namespace

PointCloud parse_pcd(const std::uint8_t* data, std::size_t size, const std::string& name, PcdFileInfo* info) {
  return Parser(data, size, name).parse(info);
}

PointCloud read_pcd(const std::filesystem::path& path, PcdFileInfo* info) {
  const std::vector<std::uint8_t> bytes = read_regular_file(path, "PCD file");
  return parse_pcd(bytes.data(), bytes.size(), path.string(), info);
}

}  // namespace trussseg
