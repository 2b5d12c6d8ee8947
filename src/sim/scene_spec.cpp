// Scene descriptions: YAML in (strict: unknown keys and bad values are errors naming the key),
// JSON out (recorded with every dataset).
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <type_traits>

#include "trussseg/core/coordinates.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/sim/scene.hpp"
#include "trussseg/sim/scene_presets.hpp"
#include "trussseg/sim/truss_family.hpp"
#include "../config/yaml_keys.hpp"
#include "trussseg/io/read_file.hpp"

namespace trussseg {

namespace {

// A YAML mapping whose keys are checked off as they are read, so leftovers can be reported.
class Map {
 public:
  Map(const YAML::Node& node, std::string source, std::string path)
      : node_(node), source_(std::move(source)), path_(std::move(path)) {
    if (!node_.IsMap()) fail(path_.empty() ? "the document" : "'" + path_ + "'", "must be a mapping");
  }

  [[noreturn]] void fail(const std::string& what, const std::string& msg) const {
    throw InputError(source_ + ": " + what + " " + msg);
  }
  std::string key_name(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  [[noreturn]] void bad(const std::string& key, const std::string& msg) const {
    fail("key '" + key_name(key) + "'", msg);
  }

  bool has(const std::string& key) {
    seen_.insert(key);
    return static_cast<bool>(node_[key]);
  }
  YAML::Node get(const std::string& key) {
    seen_.insert(key);
    return node_[key];
  }

  template <typename T>
  T scalar(const std::string& key, const YAML::Node& n, const char* type) const {
    if (!n.IsScalar()) bad(key, std::string("must be ") + type);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      bad(key, std::string("must be ") + type + " (got '" + n.Scalar() + "')");
    }
  }

  void read(const std::string& key, float& v) {
    if (!has(key)) return;
    const double d = scalar<double>(key, get(key), "a number");
    if (!std::isfinite(d)) bad(key, "must be finite");
    v = float(d);
  }
  void read(const std::string& key, int& v) {
    if (has(key)) v = scalar<int>(key, get(key), "an integer");
  }
  void read(const std::string& key, bool& v) {
    if (has(key)) v = scalar<bool>(key, get(key), "true or false");
  }
  void read(const std::string& key, std::string& v) {
    if (has(key)) v = scalar<std::string>(key, get(key), "a string");
  }
  template <typename T, int N>
  bool read_vector(const std::string& key, Eigen::Matrix<T, N, 1>& v) {
    if (!has(key)) return false;
    const YAML::Node n = get(key);
    if (!n.IsSequence() || n.size() != N) bad(key, "must be a list of " + std::to_string(N) + " numbers");
    for (int i = 0; i < N; ++i) {
      if constexpr (std::is_integral_v<T>) {
        v[i] = scalar<T>(key, n[i], "a list of integers");
      } else {
        const double d = scalar<double>(key, n[i], "a list of numbers");
        if (!std::isfinite(d)) bad(key, "must be finite");
        v[i] = T(d);
      }
    }
    return true;
  }
  /// [min, max] or one value for both.
  template <typename T>
  void read_range(const std::string& key, T& lo, T& hi) {
    if (!has(key)) return;
    const YAML::Node n = get(key);
    if (n.IsScalar()) {
      read_one(key, n, lo);
      hi = lo;
      return;
    }
    if (!n.IsSequence() || n.size() != 2) bad(key, "must be [min, max] or one value");
    read_one(key, n[0], lo);
    read_one(key, n[1], hi);
    if (hi < lo) bad(key, "has max < min");
  }

  /// Throws for the first key that was not read.
  void finish() const {
    detail::check_yaml_keys(node_, source_, path_, [&](const std::string& k) { return seen_.count(k) > 0; });
  }
  const std::string& source() const { return source_; }

 private:
  void read_one(const std::string& key, const YAML::Node& n, int& v) const { v = scalar<int>(key, n, "an integer"); }
  void read_one(const std::string& key, const YAML::Node& n, float& v) const {
    const double d = scalar<double>(key, n, "a number");
    if (!std::isfinite(d)) bad(key, "must be finite");
    v = float(d);
  }

  YAML::Node node_;
  std::string source_, path_;
  std::set<std::string> seen_;
};

// `labels: face|bar`, shared by the structure and the training bars.
void read_label_mode(Map& m, LabelMode& labels) {
  std::string s = to_string(labels);
  m.read("labels", s);
  try {
    labels = parse_label_mode(s, "x");
  } catch (const InputError&) {
    m.bad("labels", "must be face or bar (got '" + s + "')");
  }
}

TrussParams read_structure(Map& m) {
  if (m.has("family")) {
    // A member of the structure family (truss_family.hpp): the seed alone says everything.
    int seed = 0;
    m.read("family", seed);
    if (seed < 0) m.bad("family", "must be a seed >= 0");
    m.finish();
    return draw_family_truss(std::uint64_t(seed));
  }
  TrussParams p;
  std::string s = "orthogonal";
  m.read("layout", s);
  try {
    p.layout = parse_truss_layout(s, "x");
  } catch (const InputError&) {
    m.bad("layout", "must be orthogonal, crossed, tower, warren, pratt, k or space (got '" + s + "')");
  }
  m.read("bar_length", p.bar_length);
  if (!std::isfinite(p.bar_length) || p.bar_length <= 0) m.bad("bar_length", "must be > 0");
  Eigen::Vector3f size;
  Eigen::Vector3i cells;
  const bool have_size = m.read_vector("size", size), have_cells = m.read_vector("cells", cells);
  if (have_size == have_cells) m.fail("'structure'", "needs exactly one of 'size' and 'cells'");
  if (have_size) {
    try {
      p.cells = cells_for_size(size, p.bar_length, "x");
    } catch (const InputError& e) {
      const std::string msg = e.what();
      m.bad("size", msg.substr(msg.find(": ") + 2));
    }
  } else {
    if ((cells.array() < 1).any()) m.bad("cells", "must be >= 1 per axis");
    p.cells = cells;
  }
  if (p.layout == TrussLayout::Tower) {
    p.tower_base = have_size ? Eigen::Vector2f(size.head<2>())
                             : Eigen::Vector2f(p.bar_length * cells.head<2>().cast<float>());
  }
  m.read("bar_width", p.section.width);
  s = to_string(p.section.profile);
  m.read("profile", s);
  try {
    p.section.profile = parse_bar_profile(s, "x");
  } catch (const InputError&) {
    m.bad("profile", "must be box, tube, angle, ibeam or channel (got '" + s + "')");
  }
  m.read("thickness", p.section.thickness);
  m.read("tube_sides", p.section.tube_sides);
  m.read("taper", p.tower_taper);
  s = to_string(p.braces);
  m.read("braces", s);
  try {
    p.braces = parse_brace_style(s, "x");
  } catch (const InputError&) {
    m.bad("braces", "must be single or x (got '" + s + "')");
  }
  s = to_string(p.nodes);
  m.read("nodes", s);
  try {
    p.nodes = parse_node_type(s, "x");
  } catch (const InputError&) {
    m.bad("nodes", "must be plain, ball or gusset (got '" + s + "')");
  }
  m.read("ball_diameter", p.ball_diameter);
  m.read("gusset_size", p.gusset_size);
  m.read("gusset_thickness", p.gusset_thickness);
  m.read("walkway_level", p.walkway_level);
  m.read("roof", p.roof);
  m.read("plate_thickness", p.plate_thickness);
  read_label_mode(m, p.labels);
  m.finish();
  validate_truss_params(p, m.source() + ": structure");
  return p;
}

RandomBarsParams read_random_bars(Map& m) {
  RandomBarsParams p;
  m.read_range("count", p.count_min, p.count_max);
  m.read_range("length", p.length_min, p.length_max);
  m.read_range("width", p.width_min, p.width_max);
  m.read_range("distance", p.distance_min, p.distance_max);
  m.read("max_elevation", p.max_elevation);
  m.read("ground_contact", p.ground_contact);
  m.read("flat_pad", p.flat_pad);
  std::string s = "box";
  m.read("profile", s);
  try {
    p.profile = parse_bar_profile(s, "x");
  } catch (const InputError&) {
    m.bad("profile", "must be box (got '" + s + "')");
  }
  read_label_mode(m, p.labels);
  m.finish();
  validate_random_bars_params(p, m.source());
  return p;
}

}  // namespace

SceneSpec parse_scene_spec(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": not valid YAML (line " + std::to_string(e.mark.line + 1) + ": " + e.msg + ")");
  }
  if (!root || root.IsNull()) throw InputError(source + ": empty scene description");
  Map top(root, source, "");
  SceneSpec spec;
  spec.name = source;
  top.read("name", spec.name);
  if (top.has("structure")) {
    Map m(top.get("structure"), source, "structure");
    spec.structure = read_structure(m);
  }
  if (top.has("random_bars")) {
    Map m(top.get("random_bars"), source, "random_bars");
    spec.random_bars = read_random_bars(m);
  }
  if (spec.structure.has_value() == spec.random_bars.has_value())
    top.fail("the scene", "needs exactly one of 'structure' and 'random_bars'");
  spec.placement = spec.structure ? SensorPlacement::InsideStructure : SensorPlacement::Fixed;
  if (top.has("placement")) {
    std::string s;
    top.read("placement", s);
    if (s == "inside_structure")
      spec.placement = SensorPlacement::InsideStructure;
    else if (s == "fixed")
      spec.placement = SensorPlacement::Fixed;
    else
      top.bad("placement", "must be inside_structure or fixed (got '" + s + "')");
  }
  if (spec.placement == SensorPlacement::InsideStructure && !spec.structure)
    top.bad("placement", "inside_structure needs a 'structure'");
  spec.redraw_per_scan = spec.placement == SensorPlacement::Fixed && spec.random_bars.has_value();
  top.read("redraw_per_scan", spec.redraw_per_scan);
  top.read("sensor_clearance", spec.sensor_clearance);
  if (spec.sensor_clearance < 0 || spec.sensor_clearance > 100) top.bad("sensor_clearance", "must be in [0, 100] m");
  top.read("sensor_min_height", spec.sensor_min_height);
  if (spec.sensor_min_height < 0 || spec.sensor_min_height > 1000)
    top.bad("sensor_min_height", "must be in [0, 1000] m");
  top.read_vector("fixed_sensor_position", spec.fixed_sensor_position);
  if (!within_coordinate_range(spec.fixed_sensor_position))
    top.bad("fixed_sensor_position", "must lie within +-1e6 m");
  if (top.has("fixed_sensor_height")) {
    if (spec.placement != SensorPlacement::Fixed) top.bad("fixed_sensor_height", "needs placement: fixed");
    float lo = 0, hi = 0;
    top.read_range("fixed_sensor_height", lo, hi);
    if (lo < 0 || hi > 1000) top.bad("fixed_sensor_height", "must lie in [0, 1000] m");
    spec.fixed_sensor_height = Eigen::Vector2f(lo, hi);
  }
  if (top.has("terrain")) {
    Map m(top.get("terrain"), source, "terrain");
    m.read("extent", spec.terrain.extent);
    m.read("cell", spec.terrain.cell);
    m.read("amplitude", spec.terrain.amplitude);
    m.read("wavelength", spec.terrain.wavelength);
    m.read("roughness", spec.terrain.roughness);
    m.read("flatten_margin", spec.terrain.flatten_margin);
    m.finish();
  }
  validate_terrain_params(spec.terrain, source);
  if (top.has("trees")) {
    Map m(top.get("trees"), source, "trees");
    m.read_range("count", spec.trees.count_min, spec.trees.count_max);
    m.read_range("height", spec.trees.height_min, spec.trees.height_max);
    m.read_range("distance", spec.trees.distance_min, spec.trees.distance_max);
    m.finish();
  }
  validate_tree_params(spec.trees, source);
  top.finish();
  return spec;
}

SceneSpec load_scene_spec(const std::string& preset_or_path) {
  // family-N: ortho-test's world (placement, terrain, trees) around the family member of seed N.
  if (preset_or_path.rfind("family-", 0) == 0 && preset_or_path.size() > 7 && preset_or_path.size() <= 17 &&
      preset_or_path.find_first_not_of("0123456789", 7) == std::string::npos) {
    SceneSpec spec = load_scene_spec("ortho-test");
    spec.name = preset_or_path;
    spec.structure = draw_family_truss(std::stoull(preset_or_path.substr(7)));
    return spec;
  }
  for (const auto& p : builtin_scene_presets())
    if (p.name == preset_or_path) return parse_scene_spec(std::string(p.yaml), std::string(p.name));
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(preset_or_path, ec))) {
    std::string names;
    for (const auto& n : scene_preset_names()) names += (names.empty() ? "" : ", ") + n;
    throw InputError(preset_or_path + ": no such scene file or preset (presets: " + names +
                     ", and family-N for the structure family's member of seed N)");
  }
  return parse_scene_spec(read_text_file(preset_or_path, "scene file"), preset_or_path);
}

std::string scene_spec_json(const SceneSpec& spec) {
  using nlohmann::json;
  const auto vec = [](const auto& v) {
    json a = json::array();
    for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
    return a;
  };
  json j;
  j["name"] = spec.name;
  j["placement"] = spec.placement == SensorPlacement::Fixed ? "fixed" : "inside_structure";
  j["redraw_per_scan"] = spec.redraw_per_scan;
  j["sensor_clearance"] = spec.sensor_clearance;
  j["sensor_min_height"] = spec.sensor_min_height;
  j["fixed_sensor_position"] = vec(spec.fixed_sensor_position);
  if (spec.fixed_sensor_height) j["fixed_sensor_height"] = vec(*spec.fixed_sensor_height);
  if (spec.structure) {
    const TrussParams& p = *spec.structure;
    json s;
    s["layout"] = to_string(p.layout);
    s["cells"] = vec(p.cells);
    s["bar_length"] = p.bar_length;
    s["bar_width"] = p.section.width;
    s["profile"] = to_string(p.section.profile);
    if (profile_has_thickness(p.section.profile)) s["thickness"] = p.section.thickness;
    if (p.section.profile == BarProfile::Tube) s["tube_sides"] = p.section.tube_sides;
    if (p.layout == TrussLayout::Tower) {
      s["tower_base"] = vec(p.tower_base);
      s["taper"] = p.tower_taper;
    }
    // The family's keys only where they differ from the defaults, so that the paper's structures
    // record the JSON they always did.
    const TrussParams d;
    if (p.braces != d.braces) s["braces"] = to_string(p.braces);
    if (p.nodes != d.nodes) s["nodes"] = to_string(p.nodes);
    if (p.nodes == NodeType::Ball) s["ball_diameter"] = p.ball_diameter;
    if (p.nodes == NodeType::Gusset) {
      s["gusset_size"] = p.gusset_size;
      s["gusset_thickness"] = p.gusset_thickness;
    }
    if (p.walkway_level != d.walkway_level) s["walkway_level"] = p.walkway_level;
    if (p.roof) s["roof"] = true;
    if (p.walkway_level >= 0 || p.roof) s["plate_thickness"] = p.plate_thickness;
    s["labels"] = to_string(p.labels);
    j["structure"] = s;
  }
  if (spec.random_bars) {
    const RandomBarsParams& p = *spec.random_bars;
    j["random_bars"] = {{"count", {p.count_min, p.count_max}},
                        {"length", {p.length_min, p.length_max}},
                        {"width", {p.width_min, p.width_max}},
                        {"distance", {p.distance_min, p.distance_max}},
                        {"max_elevation", p.max_elevation},
                        {"ground_contact", p.ground_contact},
                        {"flat_pad", p.flat_pad},
                        {"profile", to_string(p.profile)},
                        {"labels", to_string(p.labels)}};
  }
  const TerrainParams& t = spec.terrain;
  j["terrain"] = {{"extent", t.extent},         {"cell", t.cell},           {"amplitude", t.amplitude},
                  {"wavelength", t.wavelength}, {"roughness", t.roughness}, {"flatten_margin", t.flatten_margin}};
  const TreeParams& r = spec.trees;
  j["trees"] = {{"count", {r.count_min, r.count_max}},
                {"height", {r.height_min, r.height_max}},
                {"distance", {r.distance_min, r.distance_max}}};
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace trussseg
