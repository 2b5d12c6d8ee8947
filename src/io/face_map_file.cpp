#include "trussseg/io/face_map_file.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <unordered_map>
#include <vector>

#include "trussseg/core/error.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/io/read_file.hpp"

namespace trussseg {
namespace {

constexpr const char* kFormat = "trussseg-face-map";

// Written to 0.1 mm (positions, sizes) and 1e-5 (unit vectors): far below what a scan resolves,
// and the shortest-float printing then writes a few digits where it would write nine.
// (In double: JSON numbers are doubles, and a float's widening prints all its binary digits.)
double rounded(float v, double per_unit) { return std::round(double(v) * per_unit) / per_unit; }
nlohmann::json vec(const Eigen::Vector3f& v, double per_unit) {
  return {rounded(v.x(), per_unit), rounded(v.y(), per_unit), rounded(v.z(), per_unit)};
}

Eigen::Vector3f read_vec(const nlohmann::json& j, const char* key, const std::string& where) {
  const auto& a = j.at(key);
  if (!a.is_array() || a.size() != 3) throw InputError(where + ": '" + key + "' must be an array of 3 numbers");
  Eigen::Vector3f v(a[0].get<float>(), a[1].get<float>(), a[2].get<float>());
  if (!v.allFinite()) throw InputError(where + ": '" + key + "' is not finite");
  return v;
}

float read_length(const nlohmann::json& j, const char* key, const std::string& where) {
  const float v = j.at(key).get<float>();
  if (!std::isfinite(v) || v < 0) throw InputError(where + ": '" + key + "' must be a finite number >= 0");
  return v;
}

}  // namespace

namespace {

const std::vector<std::string>& columns() {
  static const std::vector<std::string> c{"cx",    "cy",     "cz",       "nx",    "ny",     "nz",  "ax",    "ay",
                                          "az",    "width",  "length",   "residual", "views", "points", "bar", "curved"};
  return c;
}

}  // namespace

void write_face_map_json(const FaceMap& map, const std::filesystem::path& path) {
  // Bar ids renumbered 0.. in order of first face, so a file's ids are small and stable.
  std::unordered_map<std::int32_t, std::int32_t> bar;
  nlohmann::json faces = nlohmann::json::array();
  for (const MapFace& f : map.faces()) {
    std::int32_t b = -1;
    if (f.bar >= 0) b = bar.emplace(f.bar, std::int32_t(bar.size())).first->second;
    nlohmann::json row = nlohmann::json::array();
    for (const auto& [v, per_unit] : {std::pair{f.centre, 1e4}, {f.normal, 1e5}, {f.axis, 1e5}})
      for (int k = 0; k < 3; ++k) row.push_back(rounded(v[k], per_unit));
    row.insert(row.end(), {rounded(f.width, 1e4), rounded(f.length, 1e4), rounded(f.residual, 1e4)});
    row.insert(row.end(), {nlohmann::json(f.views), nlohmann::json(f.points), nlohmann::json(b),
                           nlohmann::json(f.shape == FaceShape::Curved ? 1 : 0)});
    faces.push_back(std::move(row));
  }
  const nlohmann::json j{{"format", kFormat}, {"version", 2}, {"scans", map.scans()}, {"columns", columns()}, {"faces", faces}};
  write_file_atomically(path, [&](std::ostream& out) { out << j.dump() << "\n"; });
}

namespace {

// Version 1: an object per face.
MapFace face_v1(const nlohmann::json& f, const std::string& where) {
  MapFace m;
  m.centre = read_vec(f, "centre", where);
  m.normal = read_vec(f, "normal", where);
  m.axis = read_vec(f, "axis", where);
  m.width = read_length(f, "width", where);
  m.length = read_length(f, "length", where);
  m.residual = read_length(f, "residual", where);
  m.views = f.at("views").get<std::uint32_t>();
  m.points = f.at("points").get<std::uint64_t>();
  m.bar = f.at("bar").get<std::int32_t>();
  const std::string shape = f.at("shape").get<std::string>();
  if (shape != "planar" && shape != "curved") throw InputError(where + ": 'shape' must be planar or curved");
  m.shape = shape == "curved" ? FaceShape::Curved : FaceShape::Planar;
  return m;
}

// Version 2: a row of the file's columns.
MapFace face_v2(const nlohmann::json& row, const std::string& where) {
  if (!row.is_array() || row.size() != columns().size())
    throw InputError(where + ": must be an array of " + std::to_string(columns().size()) + " numbers (the columns)");
  auto vec3 = [&](std::size_t k, const char* what) {
    Eigen::Vector3f v(row[k].get<float>(), row[k + 1].get<float>(), row[k + 2].get<float>());
    if (!v.allFinite()) throw InputError(where + ": " + what + " is not finite");
    return v;
  };
  auto length = [&](std::size_t k) {
    const float v = row[k].get<float>();
    if (!std::isfinite(v) || v < 0) throw InputError(where + ": '" + columns()[k] + "' must be a finite number >= 0");
    return v;
  };
  MapFace m;
  m.centre = vec3(0, "the centre");
  m.normal = vec3(3, "the normal");
  m.axis = vec3(6, "the axis");
  m.width = length(9);
  m.length = length(10);
  m.residual = length(11);
  m.views = row[12].get<std::uint32_t>();
  m.points = row[13].get<std::uint64_t>();
  m.bar = row[14].get<std::int32_t>();
  const int curved = row[15].get<int>();
  if (curved != 0 && curved != 1) throw InputError(where + ": 'curved' must be 0 or 1");
  m.shape = curved ? FaceShape::Curved : FaceShape::Planar;
  return m;
}

}  // namespace

FaceMapFile read_face_map_json(const std::filesystem::path& path) {
  const std::string name = path.string();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(path, "face map"));
  } catch (const nlohmann::json::exception&) {
    throw InputError(name + ": not a JSON file");
  }
  const int version = j.is_object() ? j.value("version", 0) : 0;
  if (!j.is_object() || j.value("format", "") != kFormat || (version != 1 && version != 2))
    throw InputError(name + ": not a trussseg face map (format '" + kFormat + "', version 1 or 2)");
  FaceMapFile out;
  try {
    out.scans = j.at("scans").get<std::size_t>();
    if (version == 2 && j.at("columns").get<std::vector<std::string>>() != columns())
      throw InputError(name + ": 'columns' must be the version's own, in order");
    const auto& faces = j.at("faces");
    if (!faces.is_array()) throw InputError(name + ": 'faces' must be an array");
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const std::string where = name + ": face " + std::to_string(i);
      MapFace m = version == 1 ? face_v1(faces[i], where) : face_v2(faces[i], where);
      if (std::abs(m.normal.norm() - 1) > 1e-3f || std::abs(m.axis.norm() - 1) > 1e-3f)
        throw InputError(where + ": 'normal' and 'axis' must be unit vectors");
      if (m.bar < -1 || std::size_t(m.bar) > faces.size()) throw InputError(where + ": 'bar' out of range");
      out.faces.push_back(m);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(name + ": a missing or mistyped value (" + std::string(e.what()) + ")");
  }
  return out;
}

}  // namespace trussseg
