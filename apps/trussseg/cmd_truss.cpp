// trussseg truss: generate a lattice structure and export it as a Gazebo model and/or a mesh.
#include <charconv>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/sim/mesh_io.hpp"
#include "trussseg/sim/scene.hpp"
#include "trussseg/sim/scene_presets.hpp"
#include "trussseg/sim/sdf.hpp"
#include "trussseg/sim/truss.hpp"

namespace trussseg::cli {

namespace {

struct TrussOptions {
  std::string layout = "orthogonal", size, cells, profile = "box", labels = "face", sdf, mesh, name = "truss";
  std::vector<std::string> out;  // -o: .sdf and/or .ply / .obj
  std::string scene;
  std::uint64_t seed = 0;
  bool structure_options = false;  // any of the structure options was given
  float bar_length = 2.0f, bar_width = 0.15f, thickness = 0.012f, taper = 0.4f;
  int tube_sides = 12;
};

// "a,b,c" -> three numbers; anything else is an InputError naming the option.
template <typename T>
Eigen::Matrix<T, 3, 1> triple(const std::string& text, const std::string& option) {
  Eigen::Matrix<T, 3, 1> v;
  std::size_t pos = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t end = k < 2 ? text.find(',', pos) : text.size();
    if (end == std::string::npos)
      throw InputError(option + ": expected three comma-separated numbers, got '" + text + "'");
    const char* first = text.data() + pos;
    const char* last = text.data() + end;
    T value{};
    const auto r = std::from_chars(first, last, value);
    if (r.ec != std::errc() || r.ptr != last)
      throw InputError(option + ": '" + std::string(first, last) + "' is not a number");
    v[k] = value;
    pos = end + 1;
  }
  return v;
}

// --scene: the whole simulated world (terrain, trees, structure or training bars) of one seed.
void run_scene(const TrussOptions& o) {
  if (o.structure_options) throw InputError("--scene: the structure comes from the scene; drop the structure options");
  const SceneSpec spec = load_scene_spec(o.scene);
  const Scene s = build_scene(spec, o.seed);
  if (!o.sdf.empty()) {
    if (!spec.structure) throw InputError("-o " + o.sdf + ": scene '" + spec.name + "' has no structure to export");
    write_truss_sdf(generate_truss(*spec.structure), o.sdf, o.name);
  }
  if (!o.mesh.empty()) write_mesh(s.mesh, o.mesh);
  std::cout << "scene: " << spec.name << " seed " << o.seed << ", " << s.bars.size() << " bars, " << s.label_count
            << " labels, " << s.mesh.triangle_count() << " triangles\n";
}

void run(const TrussOptions& o) {
  if (!o.scene.empty()) return run_scene(o);
  TrussParams p;
  p.layout = parse_truss_layout(o.layout, "--layout");
  p.section.profile = parse_bar_profile(o.profile, "--profile");
  p.labels = parse_label_mode(o.labels, "--labels");
  if (!std::isfinite(o.bar_length) || o.bar_length <= 0) throw InputError("--bar-length: must be > 0");
  p.bar_length = o.bar_length;
  if (!std::isfinite(o.bar_width) || o.bar_width <= 0) throw InputError("--bar-width: must be > 0");
  if (o.bar_width > 0.5f * o.bar_length)
    throw InputError("--bar-width: must be at most half the bar length (" + std::to_string(o.bar_length) + " m)");
  p.section.width = o.bar_width;
  if (profile_has_thickness(p.section.profile) && !(o.thickness > 0 && o.thickness < 0.5f * o.bar_width))
    throw InputError("--thickness: must be > 0 and less than half the bar width");
  p.section.thickness = o.thickness;
  if (o.tube_sides < 3 || o.tube_sides > 64) throw InputError("--tube-sides: must be between 3 and 64");
  p.section.tube_sides = o.tube_sides;
  if (!(o.taper > 0 && o.taper <= 1)) throw InputError("--taper: must be in (0, 1]");
  p.tower_taper = o.taper;
  if (o.size.empty() == o.cells.empty()) throw InputError("--size/--cells: give exactly one of them");
  if (!o.size.empty()) {
    const Eigen::Vector3f size = triple<float>(o.size, "--size");
    p.cells = cells_for_size(size, p.bar_length, "--size");
    p.tower_base = size.head<2>();
  } else {
    p.cells = triple<int>(o.cells, "--cells");
    if ((p.cells.array() < 1).any() || (p.cells.array() > 1000).any())
      throw InputError("--cells: must be between 1 and 1000 per axis");
    p.tower_base = p.bar_length * p.cells.head<2>().cast<float>();
  }
  validate_truss_params(p, "truss");
  const Truss t = generate_truss(p);
  if (!o.sdf.empty()) write_truss_sdf(t, o.sdf, o.name);
  if (!o.mesh.empty()) write_mesh(t.mesh, o.mesh);

  std::ostringstream line;
  line.precision(4);
  const Eigen::Vector3f extent = t.bounds.sizes();
  line << "truss: " << to_string(p.layout) << ", ";
  if (p.layout == TrussLayout::Tower) line << p.cells.z() << " levels";
  else line << p.cells.x() << "x" << p.cells.y() << "x" << p.cells.z() << " cells";
  line << ", " << extent.x() << " x " << extent.y() << " x " << extent.z() << " m, " << t.bars.size() << " bars, "
       << t.label_count << " labels (" << to_string(p.labels) << "), " << t.mesh.triangle_count() << " triangles";
  std::cout << line.str() << "\n";
}

}  // namespace

void add_truss_command(CLI::App& app) {
  auto o = std::make_shared<TrussOptions>();
  auto* cmd = app.add_subcommand("truss", "Generate a lattice structure; export a Gazebo model (SDF) and/or a mesh");
  cmd->add_option("--layout", o->layout, "orthogonal | crossed | tower | warren | pratt | k | space")->capture_default_str();
  cmd->add_option("--size", o->size,
                  "X,Y,Z overall size in metres, node centre to node centre (tower: base X, Y and height Z); "
                  "rounded to whole bars per axis");
  cmd->add_option("--cells", o->cells, "NX,NY,NZ cells per axis (instead of --size; tower: NZ levels)");
  cmd->add_option("--bar-length", o->bar_length, "node spacing (m)")->capture_default_str();
  cmd->add_option("--bar-width", o->bar_width, "section side / tube diameter / angle leg, flange width (m)")
      ->capture_default_str();
  cmd->add_option("--profile", o->profile, "box | tube | angle | ibeam | channel")->capture_default_str();
  cmd->add_option("--thickness", o->thickness, "angle, ibeam and channel profiles: plate thickness (m)")->capture_default_str();
  cmd->add_option("--tube-sides", o->tube_sides, "tube profile: polygon sides")->capture_default_str();
  cmd->add_option("--taper", o->taper, "tower: top width / base width")->capture_default_str();
  cmd->add_option("--labels", o->labels, "face (one label per planar face) | bar (one per bar)")->capture_default_str();
  cmd->add_option("-o,--out", o->out,
                  "write a Gazebo model (SDFormat 1.7) to FILE.sdf and/or the labelled mesh to FILE.ply or FILE.obj");
  cmd->add_option("--sdf", o->sdf)->group("");  // former spellings of -o FILE.sdf, FILE.ply
  cmd->add_option("--mesh", o->mesh)->group("");
  cmd->add_option("--name", o->name, "model name in the SDF")->capture_default_str();
  cmd->add_option("--scene", o->scene,
                  "instead of a bare structure, a scene preset (" + join_names(scene_preset_names()) +
                      ") or YAML file: "
                      "the mesh gets the whole world (terrain and trees label 0), the SDF its structure");
  cmd->add_option("--seed", o->seed, "with --scene: the scene's seed")->capture_default_str();
  cmd->callback([o, cmd] {
    for (const char* opt : {"--layout", "--size", "--cells", "--bar-length", "--bar-width", "--profile", "--thickness",
                            "--tube-sides", "--taper", "--labels"})
      if (cmd->count(opt) > 0) o->structure_options = true;
    std::string ply, obj;
    route_outputs(o->out, {{".sdf", &o->sdf}, {".ply", &ply}, {".obj", &obj}});
    if (!ply.empty() && !obj.empty()) throw InputError("-o " + obj + ": a second mesh (also " + ply + ")");
    if (!ply.empty() || !obj.empty()) {
      if (!o->mesh.empty()) throw InputError("-o " + ply + obj + ": a second mesh (also " + o->mesh + ")");
      o->mesh = ply + obj;
    }
    run(*o);
  });
}

}  // namespace trussseg::cli
