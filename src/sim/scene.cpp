// build_scene: terrain, then the structure (or the loose training bars), then trees around them.
// Each part draws from its own random stream, so e.g. a different tree count leaves the terrain
// unchanged.
#include "trussseg/sim/scene.hpp"

#include <algorithm>
#include <optional>

#include "trussseg/core/error.hpp"

namespace trussseg {

namespace {

BarSegment segment_of(const Bar& b) { return {b.a, b.b, 0.5f * b.section.width}; }

}  // namespace

Scene build_scene(const SceneSpec& spec, std::uint64_t seed) {
  if (spec.structure.has_value() == spec.random_bars.has_value())
    throw InputError("scene " + spec.name + ": needs exactly one of a structure and random bars");
  Rng terrain_rng(derive_seed(seed, 1)), tree_rng(derive_seed(seed, 2)), bar_rng(derive_seed(seed, 3));
  Scene scene;
  scene.fixed_sensor = spec.fixed_sensor_position;
  if (spec.fixed_sensor_height) {
    Rng height_rng(derive_seed(seed, 4));  // a stream of its own: the other parts stay as they were
    scene.fixed_sensor.z() = float(height_rng.uniform(spec.fixed_sensor_height->x(), spec.fixed_sensor_height->y()));
  }
  TreeObstacles keep_clear;
  Eigen::Vector2f centre(0, 0);

  std::optional<Truss> truss;
  std::size_t truss_begin = 0, truss_end = 0;  // the structure's triangles (plates included: label 0)
  if (spec.structure) {
    truss = generate_truss(*spec.structure);
    keep_clear.footprint = Eigen::AlignedBox2f(truss->bounds.min().head<2>(), truss->bounds.max().head<2>());
  }
  Eigen::AlignedBox2f flat = keep_clear.footprint;
  if (spec.random_bars && spec.random_bars->flat_pad > 0) {
    const Eigen::Vector2f s = scene.fixed_sensor.head<2>(), r = Eigen::Vector2f::Constant(spec.random_bars->flat_pad);
    flat = Eigen::AlignedBox2f(s - r, s + r);  // the terrain's pad only: trees may still stand on it
  }
  scene.terrain = make_terrain(spec.terrain, terrain_rng, flat);
  scene.mesh = heightfield_mesh(scene.terrain);

  if (truss) {
    // The ground under the footprint is flat at z = 0 and the truss's lowest surface is at z = 0.
    truss_begin = scene.mesh.triangle_count();
    scene.mesh.append(truss->mesh);
    truss_end = scene.mesh.triangle_count();
    for (const Bar& b : truss->bars) scene.bars.push_back(segment_of(b));
    scene.bars.insert(scene.bars.end(), truss->parts.begin(), truss->parts.end());
    scene.label_count = truss->label_count;
  } else {
    const RandomBarsParams& p = *spec.random_bars;
    const Eigen::Vector3f sensor = scene.fixed_sensor;
    std::vector<Bar> bars = add_random_bars(scene.mesh, p, scene.terrain, sensor, spec.sensor_clearance, 1, bar_rng);
    for (const Bar& b : bars) {
      scene.bars.push_back(segment_of(b));
      keep_clear.bars.push_back(scene.bars.back());
      scene.label_count = std::max(scene.label_count, b.first_label + b.label_count - 1);
    }
    keep_clear.points.push_back(sensor);
    centre = sensor.head<2>();
  }
  keep_clear.clearance = std::max(0.5f, spec.sensor_clearance);
  const std::size_t before_trees = scene.mesh.triangle_count();
  add_trees(scene.mesh, spec.trees, scene.terrain, centre, keep_clear, tree_rng);
  // Materials for the sensor's reflectivity: the bars (and the structure's plates) are steel, the
  // trees added last vegetation, the rest (the terrain) terrain.
  scene.mesh.materials.resize(scene.mesh.triangle_count());
  for (std::size_t i = 0; i < scene.mesh.materials.size(); ++i)
    scene.mesh.materials[i] = scene.mesh.labels[i] > 0 || (i >= truss_begin && i < truss_end) ? Material::Steel
                              : i >= before_trees      ? Material::Vegetation
                                                       : Material::Terrain;

  // Bounds of the bars' surfaces: the segments widened by the half-diagonal of their sections.
  for (const BarSegment& b : scene.bars) {
    const Eigen::Vector3f r = Eigen::Vector3f::Constant(b.half_width * 1.4143f);
    scene.structure_bounds.extend(b.a.cwiseMin(b.b) - r);
    scene.structure_bounds.extend(b.a.cwiseMax(b.b) + r);
  }
  if (truss) scene.structure_bounds = truss->bounds;
  return scene;
}

}  // namespace trussseg
