// Truss geometry against counts and sizes known from the grid.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <set>

#include "trussseg/core/error.hpp"
#include "trussseg/sim/truss.hpp"
#include "truss_geometry.hpp"

using namespace trussseg;

using namespace trussseg::test;

TEST(Truss, OrthogonalBarCountsForTwoCubedGrid) {
  const Truss t = generate_truss(grid(TrussLayout::Orthogonal, 2, 2, 2));
  // X bars: nx (ny+1) (nz+1) = 18, the same for Y and Z by symmetry.
  EXPECT_EQ(t.bars.size(), 54u);
  int along[3] = {0, 0, 0};
  for (const Bar& b : t.bars) {
    const Eigen::Vector3f d = (b.b - b.a).cwiseAbs();
    int axis;
    d.maxCoeff(&axis);
    EXPECT_NEAR(d.sum() - d[axis], 0.0f, 1e-6f) << "bar not axis-aligned";
    ++along[axis];
  }
  EXPECT_EQ(along[0], 18);
  EXPECT_EQ(along[1], 18);
  EXPECT_EQ(along[2], 18);
  EXPECT_EQ(t.label_count, 6u * 54u);
  EXPECT_EQ(t.mesh.triangle_count(), 12u * 54u);
}

TEST(Truss, CrossedAddsOneBracePerSideFaceCell) {
  const Truss o = generate_truss(grid(TrussLayout::Orthogonal, 3, 2, 2));
  const Truss c = generate_truss(grid(TrussLayout::Crossed, 3, 2, 2));
  // 2 faces of nx * nz cells and 2 of ny * nz.
  EXPECT_EQ(c.bars.size() - o.bars.size(), std::size_t(2 * 3 * 2 + 2 * 2 * 2));
  int inclined = 0;
  for (const Bar& b : c.bars) {
    const Eigen::Vector3f d = (b.b - b.a).normalized();
    if (std::abs(d.z()) > 0.1f && std::abs(d.z()) < 0.9f) {
      ++inclined;
      EXPECT_NEAR(std::abs(d.z()), std::sqrt(0.5f), 1e-5f);  // cubic cells: 45 degrees
      // A brace lies in a side face: x or y is constant and on the grid's boundary.
      const bool in_x_face = std::abs(b.a.x() - b.b.x()) < 1e-5f && std::abs(std::abs(b.a.x()) - 3.0f) < 1e-4f;
      const bool in_y_face = std::abs(b.a.y() - b.b.y()) < 1e-5f && std::abs(std::abs(b.a.y()) - 2.0f) < 1e-4f;
      EXPECT_TRUE(in_x_face || in_y_face);
    }
  }
  EXPECT_EQ(inclined, 20);
}

TEST(Truss, BarLengthsWidthsAndBounds) {
  TrussParams p = grid(TrussLayout::Orthogonal, 2, 3, 4);
  p.bar_length = 1.5f;
  p.section.width = 0.2f;
  const Truss t = generate_truss(p);
  const float L = 1.5f, w = 0.2f;
  for (const Bar& b : t.bars) {
    const float len = (b.b - b.a).norm();
    const bool vertical = std::abs(b.b.z() - b.a.z()) > 1e-4f;
    // Horizontal bars stop at the vertical bars' faces; vertical bars own the node cubes.
    if (vertical)
      EXPECT_TRUE(std::abs(len - L) < 1e-4f || std::abs(len - (L + w)) < 1e-4f) << len;
    else
      EXPECT_NEAR(len, L - w, 1e-4f);
  }
  // Section: every vertex of a box bar is at half the width from its axis along both sides.
  const Bar& b0 = t.bars.front();
  for (int v = 0; v < 8; ++v) {
    const Eigen::Vector3f q = t.mesh.vertices[v] - b0.a;
    const Eigen::Vector3f d = (b0.b - b0.a).normalized();
    EXPECT_NEAR(std::abs(q.dot(b0.side)), w / 2, 1e-5f);
    EXPECT_NEAR(std::abs(q.dot(d.cross(b0.side))), w / 2, 1e-5f);
  }
  EXPECT_NEAR(t.bounds.min().z(), 0.0f, 1e-6f);
  EXPECT_NEAR(t.bounds.max().z(), 4 * L + w, 1e-4f);
  EXPECT_NEAR(t.bounds.sizes().x(), 2 * L + w, 1e-4f);
  EXPECT_NEAR(t.bounds.sizes().y(), 3 * L + w, 1e-4f);
  EXPECT_NEAR(t.bounds.center().x(), 0.0f, 1e-5f);
  EXPECT_NEAR(t.bounds.center().y(), 0.0f, 1e-5f);
}

TEST(Truss, BoxBarsAreClosedOutwardAndDoNotOverlap) {
  TrussParams p = grid(TrussLayout::Crossed, 2, 2, 2);
  p.labels = LabelMode::Bar;
  const Truss t = generate_truss(p);
  ASSERT_EQ(t.label_count, t.bars.size());
  for (std::uint32_t l = 1; l <= t.label_count; ++l) {
    const auto tris = triangles_with_label(t.mesh, l);
    ASSERT_EQ(tris.size(), 12u);
    EXPECT_TRUE(closed_and_consistent(tris)) << "bar " << l;
    const Bar& b = t.bars[l - 1];
    const double expected = (b.b - b.a).norm() * double(b.section.width) * b.section.width;
    EXPECT_NEAR(signed_volume(t.mesh, tris), expected, 1e-4 * expected) << "bar " << l;
  }
  // No two axis-aligned bars share interior volume (their boxes may touch).
  std::vector<Eigen::AlignedBox3f> boxes;
  for (std::uint32_t l = 1; l <= t.label_count; ++l) {
    const Bar& b = t.bars[l - 1];
    const Eigen::Vector3f d = (b.b - b.a).cwiseAbs();
    if ((d.array() > 1e-5f).count() != 1) continue;  // braces: checked below
    Eigen::AlignedBox3f box;
    for (const auto& tri : triangles_with_label(t.mesh, l))
      for (int k = 0; k < 3; ++k) box.extend(t.mesh.vertices[tri[k]]);
    boxes.push_back(box);
  }
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (std::size_t j = i + 1; j < boxes.size(); ++j) {
      const Eigen::AlignedBox3f in = boxes[i].intersection(boxes[j]);
      EXPECT_TRUE(in.isEmpty() || in.sizes().minCoeff() < 1e-4f) << i << " overlaps " << j;
    }
  // Braces are shortened until no corner of theirs is inside a grid bar.
  int braces = 0;
  for (std::uint32_t l = 1; l <= t.label_count; ++l) {
    const Eigen::Vector3f d = (t.bars[l - 1].b - t.bars[l - 1].a).cwiseAbs();
    if (d.minCoeff() <= 1e-5f && (d.array() > 1e-5f).count() == 1) continue;
    ++braces;
    for (const auto& tri : triangles_with_label(t.mesh, l))
      for (int k = 0; k < 3; ++k)
        for (const auto& box : boxes) {
          const Eigen::Vector3f q = t.mesh.vertices[tri[k]];
          const bool inside = ((q - box.min()).array() > 1e-4f).all() && ((box.max() - q).array() > 1e-4f).all();
          EXPECT_FALSE(inside) << "brace " << l;
        }
  }
  EXPECT_EQ(braces, 16);
}

TEST(Truss, FaceLabelsArePlanarAndDistinct) {
  for (BarProfile profile :
       {BarProfile::Box, BarProfile::Tube, BarProfile::Angle, BarProfile::IBeam, BarProfile::Channel}) {
    TrussParams p = grid(TrussLayout::Crossed, 2, 1, 1);
    p.section.profile = profile;
    const Truss t = generate_truss(p);
    const std::uint32_t per_bar = profile == BarProfile::Box      ? 6
                                  : profile == BarProfile::Tube   ? 14
                                  : profile == BarProfile::Angle  ? 8
                                  : profile == BarProfile::IBeam  ? 14
                                                                  : 10;
    EXPECT_EQ(faces_per_bar(p.section), per_bar);
    EXPECT_EQ(t.label_count, per_bar * t.bars.size()) << to_string(profile);
    std::set<std::uint32_t> used(t.mesh.labels.begin(), t.mesh.labels.end());
    EXPECT_EQ(used.size(), t.label_count);
    EXPECT_EQ(*used.begin(), 1u);
    EXPECT_EQ(*used.rbegin(), t.label_count);
    // All triangles of one label lie in one plane and face the same way.
    std::map<std::uint32_t, std::pair<Eigen::Vector3f, float>> plane;
    for (std::size_t i = 0; i < t.mesh.triangles.size(); ++i) {
      const auto& tri = t.mesh.triangles[i];
      const Eigen::Vector3f a = t.mesh.vertices[tri[0]], b = t.mesh.vertices[tri[1]], c = t.mesh.vertices[tri[2]];
      const Eigen::Vector3f n = (b - a).cross(c - a).normalized();
      auto [it, fresh] = plane.try_emplace(t.mesh.labels[i], n, n.dot(a));
      if (fresh) continue;
      EXPECT_GT(it->second.first.dot(n), 0.9999f) << "label " << t.mesh.labels[i];
      for (const auto& v : {a, b, c}) EXPECT_NEAR(it->second.first.dot(v), it->second.second, 1e-4f);
    }
  }
}

TEST(Truss, TubeAngleIBeamAndChannelBarsAreClosedWithTheRightVolume) {
  for (BarProfile profile : {BarProfile::Tube, BarProfile::Angle, BarProfile::IBeam, BarProfile::Channel}) {
    TrussParams p = grid(TrussLayout::Orthogonal, 1, 1, 1);
    p.section.profile = profile;
    p.labels = LabelMode::Bar;
    const Truss t = generate_truss(p);
    const float w = p.section.width, th = p.section.thickness;
    // I-beam and channel alike: two flanges of w x t and a web of t x (w - 2 t).
    const double area = profile == BarProfile::Angle  ? 2 * w * th - th * th
                        : profile == BarProfile::Tube ? 0.5 * 12 * (w / 2) * (w / 2) * std::sin(2 * M_PI / 12)
                                                      : 2 * w * th + th * (w - 2 * th);
    for (std::uint32_t l = 1; l <= t.label_count; ++l) {
      const auto tris = triangles_with_label(t.mesh, l);
      EXPECT_TRUE(closed_and_consistent(tris));
      const double expected = area * (t.bars[l - 1].b - t.bars[l - 1].a).norm();
      EXPECT_NEAR(signed_volume(t.mesh, tris), expected, 1e-3 * expected) << to_string(profile);
    }
  }
}

TEST(Truss, TowerTapersAndHasLegsRingsAndBraces) {
  TrussParams p;
  p.layout = TrussLayout::Tower;
  p.cells = {1, 1, 5};
  p.tower_base = {6, 6};
  p.tower_taper = 0.5f;
  p.labels = LabelMode::Bar;
  const Truss t = generate_truss(p);
  EXPECT_EQ(t.bars.size(), std::size_t(4 * 5 + 4 * 5 + 4 * 5));  // legs, rings, braces per level
  EXPECT_NEAR(t.bounds.max().z(), 10.0f, 0.2f);
  // The top ring is narrower than the base.
  float base_x = 0, top_x = 0;
  for (const auto& v : t.mesh.vertices) {
    if (v.z() < 0.2f) base_x = std::max(base_x, v.x());
    if (v.z() > 9.8f) top_x = std::max(top_x, v.x());
  }
  EXPECT_NEAR(base_x, 3.0f, 0.2f);
  EXPECT_NEAR(top_x, 1.5f, 0.2f);
  for (std::uint32_t l = 1; l <= t.label_count; ++l) EXPECT_TRUE(closed_and_consistent(triangles_with_label(t.mesh, l)));
}

TEST(Truss, SizesRoundToWholeCells) {
  EXPECT_EQ(cells_for_size({10, 8, 18}, 2.0f, "size"), Eigen::Vector3i(5, 4, 9));
  EXPECT_EQ(cells_for_size({10.9f, 7.2f, 2.9f}, 2.0f, "size"), Eigen::Vector3i(5, 4, 1));
  EXPECT_THROW(cells_for_size({10, 8, 0.9f}, 2.0f, "size"), InputError);
  EXPECT_THROW(cells_for_size({10, -8, 4}, 2.0f, "size"), InputError);
  EXPECT_THROW(cells_for_size({10, 8, 4}, 0.0f, "size"), InputError);
}

TEST(Truss, NonsenseParametersAreInputErrors) {
  TrussParams p;
  p.section.width = -0.1f;
  EXPECT_THROW(generate_truss(p), InputError);
  p.section.width = 2.0f;
  EXPECT_THROW(generate_truss(p), InputError);
  p = TrussParams{};
  p.cells = {0, 1, 1};
  EXPECT_THROW(generate_truss(p), InputError);
  p = TrussParams{};
  p.section.profile = BarProfile::Angle;
  p.section.thickness = 0.1f;
  EXPECT_THROW(generate_truss(p), InputError);
  try {
    parse_truss_layout("diagonal", "--layout");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--layout"), std::string::npos);
  }
  EXPECT_THROW(parse_bar_profile("I-beam", "--profile"), InputError);
  EXPECT_EQ(parse_bar_profile("ibeam", "--profile"), BarProfile::IBeam);
  EXPECT_EQ(parse_bar_profile("channel", "--profile"), BarProfile::Channel);
  EXPECT_THROW(parse_truss_layout("howe", "--layout"), InputError);
  EXPECT_THROW(parse_node_type("bolt", "--nodes"), InputError);
  EXPECT_THROW(parse_brace_style("v", "--braces"), InputError);
  TrussParams g = grid(TrussLayout::Tower, 1, 1, 3);
  g.nodes = NodeType::Gusset;
  EXPECT_THROW(validate_truss_params(g, "t"), InputError);  // gussets need a grid or bridge
  TrussParams w = grid(TrussLayout::Orthogonal, 1, 1, 3);
  w.walkway_level = 4;
  EXPECT_THROW(validate_truss_params(w, "t"), InputError);
  EXPECT_THROW(parse_label_mode("vertex", "--labels"), InputError);
}

TEST(Truss, WideTowerBracesStayInsideTheirFaces) {
  // A wide, squat tower: braces are nearly horizontal and shortened a lot, but none may flip
  // (an inverted brace would run beyond its end nodes).
  TrussParams p;
  p.layout = TrussLayout::Tower;
  p.cells = {1, 1, 2};
  p.tower_base = {30, 30};
  p.tower_taper = 0.9f;
  p.section.width = 0.5f;
  p.labels = LabelMode::Bar;
  const Truss t = generate_truss(p);
  EXPECT_LE(t.bars.size(), std::size_t(4 * 2 + 4 * 2 + 4 * 2));
  EXPECT_GE(t.bars.size(), std::size_t(4 * 2 + 4 * 2));
  for (const Bar& b : t.bars) EXPECT_GT((b.b - b.a).norm(), p.section.width * 0.99f);
  EXPECT_LE(t.bounds.max().x(), 15.0f + 0.5f);
}
