// The structure family's layouts, nodes and plates against counts and sizes known from their
// geometry, and the family's draws against the ranges truss_family.hpp promises.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "trussseg/core/error.hpp"
#include "trussseg/sim/scene.hpp"
#include "trussseg/sim/truss.hpp"
#include "trussseg/sim/truss_family.hpp"
#include "truss_geometry.hpp"

using namespace trussseg;
using namespace trussseg::test;

namespace {

bool closed_label(const TriangleMesh& m, std::uint32_t label) {
  const auto tris = triangles_with_label(m, label);
  return !tris.empty() && closed_and_consistent(tris);
}

int inclined(const Truss& t) {
  int n = 0;
  for (const Bar& b : t.bars) {
    const Eigen::Vector3f d = (b.b - b.a).cwiseAbs().normalized();
    if (d.maxCoeff() < 0.999f) ++n;
  }
  return n;
}

}  // namespace

TEST(TrussFamily, BridgeBarCountsOfFourPanels) {
  // Two planes of 4 panels, 1 cell wide and high. Chords: 2 x 4 per plane; cross beams at the 5
  // bottom and 5 top nodes; verticals per plane: Warren 2, Pratt and K 5; diagonals per plane:
  // Warren and Pratt 4, K 8.
  const std::pair<TrussLayout, std::size_t> cases[] = {{TrussLayout::Warren, 4 + 16 + 10 + 8},
                                                        {TrussLayout::Pratt, 10 + 16 + 10 + 8},
                                                        {TrussLayout::KTruss, 10 + 16 + 10 + 16}};
  for (const auto& [layout, bars] : cases) {
    TrussParams p = grid(layout, 4, 1, 1);
    p.labels = LabelMode::Bar;
    const Truss t = generate_truss(p);
    EXPECT_EQ(t.bars.size(), bars) << to_string(layout);
    EXPECT_EQ(inclined(t), layout == TrussLayout::KTruss ? 16 : 8) << to_string(layout);
    for (std::uint32_t l = 1; l <= t.label_count; ++l) EXPECT_TRUE(closed_label(t.mesh, l));
    // 8 m long, 2 m wide, 2 m high (node centres) plus a bar width.
    EXPECT_NEAR(t.bounds.sizes().x(), 8.15f, 1e-4f);
    EXPECT_NEAR(t.bounds.sizes().y(), 2.15f, 1e-4f);
    EXPECT_NEAR(t.bounds.sizes().z(), 2.15f, 1e-4f);
  }
}

TEST(TrussFamily, PrattDiagonalsFallTowardMidSpan) {
  TrussParams p = grid(TrussLayout::Pratt, 4, 1, 1);
  const Truss t = generate_truss(p);
  for (const Bar& b : t.bars) {
    const Eigen::Vector3f d = b.b - b.a;
    if (std::abs(d.x()) < 1e-3f || std::abs(d.z()) < 1e-3f) continue;
    // The higher end is the one farther from x = 0.
    const Eigen::Vector3f hi = b.a.z() > b.b.z() ? b.a : b.b, lo = b.a.z() > b.b.z() ? b.b : b.a;
    EXPECT_GT(std::abs(hi.x()), std::abs(lo.x()));
  }
}

TEST(TrussFamily, SpaceFrameBracesEveryFaceOfEveryCell) {
  const Truss o = generate_truss(grid(TrussLayout::Orthogonal, 2, 1, 1));
  const Truss s = generate_truss(grid(TrussLayout::Space, 2, 1, 1));
  // Faces: xz 2 cells x 2 planes, yz 1 x 3 planes, xy 2 x 2 levels.
  EXPECT_EQ(s.bars.size() - o.bars.size(), std::size_t(4 + 3 + 4));
  int horizontal = 0;
  for (const Bar& b : s.bars) {
    const Eigen::Vector3f d = (b.b - b.a).normalized();
    if (std::abs(d.z()) < 1e-5f && std::abs(d.x()) > 0.1f && std::abs(d.y()) > 0.1f) ++horizontal;
  }
  EXPECT_EQ(horizontal, 4);
}

TEST(TrussFamily, XBraceHalvesStopAtTheFirstBracesFaces) {
  TrussParams p = grid(TrussLayout::Crossed, 1, 1, 1);
  p.braces = BraceStyle::X;
  p.labels = LabelMode::Bar;
  const Truss t = generate_truss(p);
  EXPECT_EQ(t.bars.size(), std::size_t(12 + 4 * 3));  // 4 side faces: one whole brace, two halves
  const float hw = 0.5f * p.section.width;
  // In the face y = -1: the whole brace runs from (-1, z low) up to (1, z high); no vertex of a half
  // in that face lies within its half-width slab (measured in the face).
  const Bar* whole = nullptr;
  std::vector<const Bar*> halves;
  for (const Bar& b : t.bars) {
    const Eigen::Vector3f d = (b.b - b.a).normalized();
    if (std::abs(b.a.y() + 1) > 1e-4f || std::abs(b.b.y() + 1) > 1e-4f || std::abs(d.z()) < 0.1f ||
        std::abs(d.x()) < 0.1f)
      continue;
    if ((b.b - b.a).norm() > 1.5f) whole = &b;
    else halves.push_back(&b);
  }
  ASSERT_NE(whole, nullptr);
  ASSERT_EQ(halves.size(), 2u);
  const Eigen::Vector3f d = (whole->b - whole->a).normalized(), n = Eigen::Vector3f::UnitY();
  const Eigen::Vector3f across = n.cross(d);
  for (const Bar* h : halves) {
    const std::uint32_t l = h->first_label;
    for (std::size_t i = 0; i < t.mesh.triangles.size(); ++i)
      if (t.mesh.labels[i] == l)
        for (int k = 0; k < 3; ++k)
          EXPECT_GE(std::abs((t.mesh.vertices[t.mesh.triangles[i][k]] - whole->a).dot(across)), hw - 1e-4f);
  }
  // The tower's X: legs, rings, and three bars per face and level.
  TrussParams tw;
  tw.layout = TrussLayout::Tower;
  tw.cells = {1, 1, 5};
  tw.braces = BraceStyle::X;
  EXPECT_EQ(generate_truss(tw).bars.size(), std::size_t(20 + 20 + 4 * 5 * 3));
}

TEST(TrussFamily, BallNodesAtEveryNodeGussetsWhereBracesEnd) {
  TrussParams p = grid(TrussLayout::Orthogonal, 2, 2, 2);
  p.nodes = NodeType::Ball;
  const Truss t = generate_truss(p);
  EXPECT_EQ(t.balls, 27u);
  EXPECT_EQ(t.label_count, 6u * 54u + 27u);  // each ball one label after the bars'
  const float r = 0.5f * p.ball_diameter * p.section.width;
  for (std::uint32_t l = 6 * 54 + 1; l <= t.label_count; ++l) {
    EXPECT_TRUE(closed_label(t.mesh, l));
    // Its vertices lie on a sphere of the ball's radius around a node of the grid.
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    int n = 0;
    for (std::size_t i = 0; i < t.mesh.triangles.size(); ++i)
      if (t.mesh.labels[i] == l)
        for (int k = 0; k < 3; ++k) c += t.mesh.vertices[t.mesh.triangles[i][k]], ++n;
    c /= float(n);
    EXPECT_NEAR(std::fmod(c.x() + 10, 2.0f), 0.0f, 1e-3f);
    EXPECT_NEAR(std::fmod(c.z() - 0.075f + 10, 2.0f), 0.0f, 1e-3f);
    for (std::size_t i = 0; i < t.mesh.triangles.size(); ++i)
      if (t.mesh.labels[i] == l)
        for (int k = 0; k < 3; ++k) EXPECT_NEAR((t.mesh.vertices[t.mesh.triangles[i][k]] - c).norm(), r, 1e-4f);
  }
  // Gussets: a crossed 2 x 1 x 1 grid has 2 + 2 + 1 + 1 = 6 braces, each with two ends at
  // distinct (node, face, quadrant) places.
  TrussParams g = grid(TrussLayout::Crossed, 2, 1, 1);
  g.nodes = NodeType::Gusset;
  g.labels = LabelMode::Bar;
  const Truss tg = generate_truss(g);
  EXPECT_EQ(tg.gussets, 12u);
  EXPECT_EQ(tg.label_count, tg.bars.size() + 12u);
  for (std::uint32_t l = tg.bars.size() + 1; l <= tg.label_count; ++l) EXPECT_TRUE(closed_label(tg.mesh, l));
}

TEST(TrussFamily, PlatesAreLabelZeroSteelAndRestOnTheirLevel) {
  TrussParams p = grid(TrussLayout::Orthogonal, 3, 3, 2);
  p.walkway_level = 1;
  p.roof = true;
  const Truss t = generate_truss(p);
  EXPECT_EQ(t.plates, 2u);
  ASSERT_EQ(t.mesh.materials.size(), t.mesh.triangle_count());
  std::size_t zero = 0;
  float top = 0;
  Eigen::AlignedBox3f walk;
  for (std::size_t i = 0; i < t.mesh.triangles.size(); ++i) {
    EXPECT_EQ(t.mesh.materials[i], Material::Steel);
    if (t.mesh.labels[i] != 0) continue;
    ++zero;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f v = t.mesh.vertices[t.mesh.triangles[i][k]];
      top = std::max(top, v.z());
      if (v.z() < 3) walk.extend(v);
    }
  }
  EXPECT_EQ(zero, 24u);  // two boxes
  const float hw = 0.075f;
  // The walkway rests on level 1's bars (top at 2 + 2 hw), over the middle cell along y.
  EXPECT_NEAR(walk.min().z(), 2 + 2 * hw + 0.001f, 1e-4f);
  EXPECT_NEAR(walk.max().z(), 2 + 2 * hw + 0.001f + p.plate_thickness, 1e-4f);
  EXPECT_NEAR(walk.min().y(), -1 - hw - 0.025f, 1e-4f);
  EXPECT_NEAR(walk.max().y(), 1 + hw + 0.025f, 1e-4f);
  EXPECT_NEAR(top, 4 + 2 * hw + 0.001f + p.plate_thickness, 1e-4f);
  // In a scene the plates stay label 0 and steel, and keep the sensor clear.
  SceneSpec spec = load_scene_spec("ortho-test");
  spec.structure = p;
  const Scene s = build_scene(spec, 3);
  std::size_t steel_zero = 0;
  for (std::size_t i = 0; i < s.mesh.triangle_count(); ++i)
    steel_zero += s.mesh.labels[i] == 0 && s.mesh.materials[i] == Material::Steel;
  EXPECT_EQ(steel_zero, 24u);
  EXPECT_GT(s.bars.size(), t.bars.size());
}

TEST(TrussFamily, DrawsCoverEveryKindWithinTheStatedRanges) {
  std::set<std::string> kinds;
  std::set<BarProfile> profiles;
  std::set<NodeType> nodes;
  for (std::uint64_t seed = 5000; seed < 5045; ++seed) {
    const TrussParams p = draw_family_truss(seed);
    if (seed < 5009) kinds.insert(family_kind(seed));
    profiles.insert(p.section.profile);
    nodes.insert(p.nodes);
    EXPECT_GE(p.section.width, 0.05f);
    EXPECT_LE(p.section.width, 0.30f);
    EXPECT_GE(p.bar_length, 1.0f);
    EXPECT_LE(p.bar_length, 3.0f);
    const std::string kind = family_kind(seed);
    const TrussLayout expect = kind == "ortho"                         ? TrussLayout::Orthogonal
                               : kind == "crossed" || kind == "xbraced" ? TrussLayout::Crossed
                               : kind == "warren"                      ? TrussLayout::Warren
                               : kind == "pratt"                       ? TrussLayout::Pratt
                               : kind == "k"                           ? TrussLayout::KTruss
                               : kind == "space"                       ? TrussLayout::Space
                                                                       : TrussLayout::Tower;
    EXPECT_EQ(p.layout, expect) << seed;
    EXPECT_EQ(p.braces == BraceStyle::X, kind == "xbraced" || kind == "xtower") << seed;
    const Truss t = generate_truss(p);  // every draw builds
    EXPECT_GT(t.bars.size(), 10u);
    // Deterministic: the same seed, the same structure.
    EXPECT_EQ(generate_truss(draw_family_truss(seed)).mesh.vertices, t.mesh.vertices);
  }
  EXPECT_EQ(kinds.size(), std::size_t(kFamilyKinds));
  EXPECT_EQ(profiles.size(), 5u);
  EXPECT_EQ(nodes.size(), 3u);
  // The scene preset family-N puts the member into ortho-test's world.
  const SceneSpec spec = load_scene_spec("family-5003");
  ASSERT_TRUE(spec.structure.has_value());
  EXPECT_EQ(spec.structure->layout, draw_family_truss(5003).layout);
  EXPECT_EQ(spec.terrain.extent, load_scene_spec("ortho-test").terrain.extent);
  EXPECT_THROW(load_scene_spec("family-x1"), InputError);
}
