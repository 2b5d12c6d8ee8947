#include "trussseg/sim/truss.hpp"

#include <array>
#include <cmath>
#include <set>
#include <sstream>

#include "trussseg/core/error.hpp"

namespace trussseg {

TrussLayout parse_truss_layout(const std::string& name, const std::string& what) {
  if (name == "orthogonal") return TrussLayout::Orthogonal;
  if (name == "crossed") return TrussLayout::Crossed;
  if (name == "tower") return TrussLayout::Tower;
  if (name == "warren") return TrussLayout::Warren;
  if (name == "pratt") return TrussLayout::Pratt;
  if (name == "k") return TrussLayout::KTruss;
  if (name == "space") return TrussLayout::Space;
  throw InputError(what + ": unknown layout '" + name +
                   "' (expected orthogonal, crossed, tower, warren, pratt, k or space)");
}

BraceStyle parse_brace_style(const std::string& name, const std::string& what) {
  if (name == "single") return BraceStyle::Single;
  if (name == "x") return BraceStyle::X;
  throw InputError(what + ": unknown bracing '" + name + "' (expected single or x)");
}

NodeType parse_node_type(const std::string& name, const std::string& what) {
  if (name == "plain") return NodeType::Plain;
  if (name == "ball") return NodeType::Ball;
  if (name == "gusset") return NodeType::Gusset;
  throw InputError(what + ": unknown node type '" + name + "' (expected plain, ball or gusset)");
}

const char* to_string(BraceStyle b) { return b == BraceStyle::X ? "x" : "single"; }

const char* to_string(NodeType n) {
  switch (n) {
    case NodeType::Plain: return "plain";
    case NodeType::Ball: return "ball";
    case NodeType::Gusset: return "gusset";
  }
  return "plain";
}

const char* to_string(TrussLayout l) {
  switch (l) {
    case TrussLayout::Orthogonal: return "orthogonal";
    case TrussLayout::Crossed: return "crossed";
    case TrussLayout::Tower: return "tower";
    case TrussLayout::Warren: return "warren";
    case TrussLayout::Pratt: return "pratt";
    case TrussLayout::KTruss: return "k";
    case TrussLayout::Space: return "space";
  }
  return "orthogonal";
}

Eigen::Vector3i cells_for_size(const Eigen::Vector3f& size, float bar_length, const std::string& what) {
  if (!(bar_length > 0) || !std::isfinite(bar_length))
    throw InputError(what + ": bar length must be a positive number");
  Eigen::Vector3i cells;
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(size[k]) || size[k] <= 0)
      throw InputError(what + ": every size must be a positive number of metres");
    const double c = std::round(double(size[k]) / bar_length);
    if (c < 1) {
      std::ostringstream m;
      m << what << ": size " << size[k] << " m is less than half a bar length (" << bar_length << " m)";
      throw InputError(m.str());
    }
    if (c > 1000) throw InputError(what + ": more than 1000 cells along one axis");
    cells[k] = static_cast<int>(c);
  }
  return cells;
}

void validate_truss_params(const TrussParams& p, const std::string& what) {
  const auto fail = [&](const std::string& field, const std::string& msg) {
    throw InputError(what + ": " + field + " " + msg);
  };
  if (!std::isfinite(p.bar_length) || p.bar_length <= 0) fail("bar_length", "must be > 0");
  const float w = p.section.width;
  if (!std::isfinite(w) || w <= 0) fail("bar_width", "must be > 0");
  // Wider than half the node spacing, the node regions would swallow the bars.
  if (w > 0.5f * p.bar_length) fail("bar_width", "must be at most half the bar length");
  if (profile_has_thickness(p.section.profile) &&
      (!std::isfinite(p.section.thickness) || p.section.thickness <= 0 || p.section.thickness >= 0.5f * w))
    fail("thickness", "must be > 0 and less than half the bar width");
  if (p.section.profile == BarProfile::Tube && (p.section.tube_sides < 3 || p.section.tube_sides > 64))
    fail("tube_sides", "must be between 3 and 64");
  if ((p.cells.array() < 1).any() || (p.cells.array() > 1000).any())
    fail("cells", "must be between 1 and 1000 per axis");
  // 200k nodes are some 600k bars and 7 million triangles: far beyond any real structure.
  if (std::int64_t(p.cells.x() + 1) * (p.cells.y() + 1) * (p.cells.z() + 1) > 200'000)
    fail("cells", "give more than 200000 nodes");
  if (p.layout == TrussLayout::Tower) {
    if (!p.tower_base.allFinite() || (p.tower_base.array() <= 2 * w).any())
      fail("size", "of the tower base must exceed twice the bar width");
    if (!std::isfinite(p.tower_taper) || p.tower_taper <= 0 || p.tower_taper > 1)
      fail("taper", "must be in (0, 1]");
    if ((p.tower_taper * p.tower_base.array() <= 2 * w).any())
      fail("taper", "leaves a top narrower than twice the bar width");
  }
  if (p.nodes == NodeType::Ball && (!std::isfinite(p.ball_diameter) || p.ball_diameter < 1 || p.ball_diameter > 5))
    fail("ball_diameter", "must be between 1 and 5 bar widths");
  if (p.nodes == NodeType::Gusset) {
    if (p.layout == TrussLayout::Tower) fail("nodes", "gusset plates need a grid or bridge layout, not tower");
    if (!std::isfinite(p.gusset_size) || p.gusset_size < 1.5f || p.gusset_size * w > 0.5f * p.bar_length)
      fail("gusset_size", "must be at least 1.5 bar widths and at most half the bar length");
    if (!std::isfinite(p.gusset_thickness) || p.gusset_thickness <= 0 || p.gusset_thickness >= 0.5f * w)
      fail("gusset_thickness", "must be > 0 and less than half the bar width");
  }
  if (p.walkway_level < -1 || p.walkway_level > p.cells.z()) fail("walkway_level", "must be -1 (none) or a level 0 .. nz");
  if ((p.walkway_level >= 0 || p.roof) && (!std::isfinite(p.plate_thickness) || p.plate_thickness <= 0 ||
                                           p.plate_thickness > 0.2f))
    fail("plate_thickness", "must be in (0, 0.2] m");
}

namespace {

// A closed, outward box with edges along the orthonormal right-handed axes a, b, c and half
// extents h, centred on `centre`, all its triangles labelled `label`.
void append_box(TriangleMesh& mesh, const Eigen::Vector3f& centre, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                const Eigen::Vector3f& c, const Eigen::Vector3f& h, std::uint32_t label) {
  const int base = static_cast<int>(mesh.vertices.size());
  for (int k = 0; k < 8; ++k)
    mesh.vertices.push_back(centre + ((k & 1) ? h.x() : -h.x()) * a + ((k & 2) ? h.y() : -h.y()) * b +
                            ((k & 4) ? h.z() : -h.z()) * c);
  // Faces as counter-clockwise corner quadruples seen from outside.
  const int quads[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (const auto& q : quads) {
    mesh.triangles.emplace_back(base + q[0], base + q[1], base + q[2]);
    mesh.triangles.emplace_back(base + q[0], base + q[2], base + q[3]);
    mesh.labels.insert(mesh.labels.end(), 2, label);
  }
}

// A closed, outward UV sphere (12 segments, 6 stacks), all its triangles labelled `label`.
void append_ball(TriangleMesh& mesh, const Eigen::Vector3f& centre, float radius, std::uint32_t label) {
  constexpr int kSeg = 12, kStack = 6;
  const int base = static_cast<int>(mesh.vertices.size());
  mesh.vertices.push_back(centre - radius * Eigen::Vector3f::UnitZ());  // south pole: base
  for (int i = 1; i < kStack; ++i) {
    const double th = M_PI * i / kStack - M_PI / 2;
    for (int j = 0; j < kSeg; ++j) {
      const double ph = 2 * M_PI * j / kSeg;
      mesh.vertices.push_back(centre + radius * Eigen::Vector3f(float(std::cos(th) * std::cos(ph)),
                                                                float(std::cos(th) * std::sin(ph)), float(std::sin(th))));
    }
  }
  const int north = static_cast<int>(mesh.vertices.size()) - base;
  mesh.vertices.push_back(centre + radius * Eigen::Vector3f::UnitZ());
  const auto ring = [&](int i, int j) { return base + 1 + (i - 1) * kSeg + (j % kSeg); };
  for (int j = 0; j < kSeg; ++j) {
    mesh.triangles.emplace_back(base, ring(1, j + 1), ring(1, j));
    mesh.triangles.emplace_back(base + north, ring(kStack - 1, j), ring(kStack - 1, j + 1));
    mesh.labels.insert(mesh.labels.end(), 2, label);
  }
  for (int i = 1; i + 1 < kStack; ++i)
    for (int j = 0; j < kSeg; ++j) {
      mesh.triangles.emplace_back(ring(i, j), ring(i, j + 1), ring(i + 1, j + 1));
      mesh.triangles.emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i + 1, j));
      mesh.labels.insert(mesh.labels.end(), 2, label);
    }
}

struct Builder {
  const TrussParams& p;
  Truss t;
  std::uint32_t next_label = 1;
  std::vector<Eigen::Vector3f> nodes;  // where ball nodes go
  // Gusset plates already placed: (node, face normal, quadrant), rounded to millimetres.
  std::set<std::array<long, 8>> gusset_keys;

  // Node (i, j, k) of the grid and bridge layouts: the footprint centred on x = y = 0, the lowest
  // bar surfaces at z = 0.
  Eigen::Vector3f grid_node(int i, int j, int k) const {
    const float L = p.bar_length, hw = 0.5f * p.section.width;
    return Eigen::Vector3f(i * L - 0.5f * p.cells.x() * L, j * L - 0.5f * p.cells.y() * L, hw + k * L);
  }

  void add(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& hint) {
    Bar bar;
    bar.a = a;
    bar.b = b;
    bar.side = bar_side(a, b, hint);
    bar.section = p.section;
    bar.first_label = next_label;
    next_label = append_bar_mesh(t.mesh, bar, p.labels);
    t.bars.push_back(bar);
  }

  // How far a brace along `d` in a face with the in-plane axis `axis` (the other in-plane axis
  // being perpendicular to it) is shortened at a node so that its whole section clears the
  // half-width slabs around the node's two bars along those axes.
  float brace_trim(const Eigen::Vector3f& d, const Eigen::Vector3f& axis) const {
    const float hw = 0.5f * p.section.width;
    const float s = std::abs(d.dot(axis));                  // sin of the angle to the first axis
    const float c = std::sqrt(std::max(0.0f, 1 - s * s));  // cos
    if (s < 1e-3f || c < 1e-3f) return -1;
    return hw * std::max((1 + s) / c, (1 + c) / s);
  }

  // A brace between node centres p0 and p1 in the face with normal `n` (also the direction of its
  // section's first side) and in-plane axis `axis` (vertical faces: z). At each end it meets a bar
  // along each of the face's axes; it is shortened until its whole section clears the half-width
  // slabs around both.
  void brace(const Eigen::Vector3f& p0, const Eigen::Vector3f& p1, const Eigen::Vector3f& n,
             const Eigen::Vector3f& axis = Eigen::Vector3f::UnitZ()) {
    const Eigen::Vector3f d = (p1 - p0).normalized();
    const float trim = brace_trim(d, axis);
    if (trim < 0) return;  // never for the layouts here: braces are inclined
    // A brace too flat or too steep for its width would vanish inside the nodes: leave it out.
    if ((p1 - p0).norm() - 2 * trim < p.section.width) return;
    add(p0 + trim * d, p1 - trim * d, n);
    gusset(p0, d, n, axis);
    gusset(p1, -d, n, axis);
  }

  // Both diagonals of the face p00 p10 p11 p01 (p00-p11 and p01-p10): the first whole, the second
  // in two halves that stop at the first's faces.
  void x_brace(const Eigen::Vector3f& p00, const Eigen::Vector3f& p11, const Eigen::Vector3f& p01,
               const Eigen::Vector3f& p10, const Eigen::Vector3f& n,
               const Eigen::Vector3f& axis = Eigen::Vector3f::UnitZ()) {
    brace(p00, p11, n, axis);
    const Eigen::Vector3f d1 = (p11 - p00).normalized(), d2 = (p10 - p01).normalized();
    // The crossing: the closest point of the second diagonal to the first (they are coplanar).
    const Eigen::Vector3f w0 = p01 - p00;
    const float b = d1.dot(d2), den = 1 - b * b;
    if (den < 1e-6f) return;
    const float t2 = (b * d1.dot(w0) - d2.dot(w0)) / den;
    const Eigen::Vector3f c = p01 + t2 * d2;
    const float hw = 0.5f * p.section.width, sin_t = std::sqrt(den);
    const float cross_trim = hw * (1 + std::abs(b)) / sin_t;
    for (const auto& [node, far] : {std::pair{p01, c}, std::pair{p10, c}}) {
      const Eigen::Vector3f d = (far - node).normalized();
      const float trim = brace_trim(d, axis);
      if (trim < 0 || (far - node).norm() - trim - cross_trim < p.section.width) continue;
      add(node + trim * d, far - cross_trim * d, n);
      gusset(node, d, n, axis);
    }
  }

  // A gusset plate at node `c` in the face with normal n (mid-plane through the bars' axes), a
  // square of gusset_size bar widths with one corner at the node, in the quadrant the brace
  // (direction d) leaves into.
  void gusset(const Eigen::Vector3f& c, const Eigen::Vector3f& d, const Eigen::Vector3f& n,
              const Eigen::Vector3f& axis) {
    if (p.nodes != NodeType::Gusset) return;
    const Eigen::Vector3f a2 = axis.normalized(), a1 = a2.cross(n.normalized());
    const float s1 = d.dot(a1) >= 0 ? 1.0f : -1.0f, s2 = d.dot(a2) >= 0 ? 1.0f : -1.0f;
    std::array<long, 8> key;
    for (int k = 0; k < 3; ++k) key[k] = std::lround(c[k] * 1000), key[3 + k] = std::lround(n[k] * 1000);
    key[6] = long(s1), key[7] = long(s2);
    if (!gusset_keys.insert(key).second) return;
    const float g = p.gusset_size * p.section.width;
    const Eigen::Vector3f centre = c + 0.5f * g * (s1 * a1 + s2 * a2);
    append_box(t.mesh, centre, a1, a2, a1.cross(a2), Eigen::Vector3f(0.5f * g, 0.5f * g, 0.5f * p.gusset_thickness),
               next_label++);
    for (float f : {-0.25f, 0.25f})
      t.parts.push_back({centre + f * g * s2 * a2 - 0.5f * g * a1, centre + f * g * s2 * a2 + 0.5f * g * a1,
                         0.5f * p.gusset_thickness});
    ++t.gussets;
  }

  // A horizontal plate (label 0) resting 1 mm above z_bottom over [x0, x1] x [y0, y1].
  void plate(float x0, float x1, float y0, float y1, float z_bottom) {
    const float th = p.plate_thickness;
    const Eigen::Vector3f centre(0.5f * (x0 + x1), 0.5f * (y0 + y1), z_bottom + 0.001f + 0.5f * th);
    append_box(t.mesh, centre, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitZ(),
               Eigen::Vector3f(0.5f * (x1 - x0), 0.5f * (y1 - y0), 0.5f * th), 0);
    for (float y = y0; y <= y1 + 1e-4f; y += 0.1f)
      t.parts.push_back({Eigen::Vector3f(x0, y, centre.z()), Eigen::Vector3f(x1, y, centre.z()), 0.5f * th});
    ++t.plates;
  }
};

void build_grid(Builder& g) {
  const TrussParams& p = g.p;
  const float L = p.bar_length, hw = 0.5f * p.section.width;
  const int nx = p.cells.x(), ny = p.cells.y(), nz = p.cells.z();
  const auto node = [&](int i, int j, int k) { return g.grid_node(i, j, k); };
  const Eigen::Vector3f ex = Eigen::Vector3f::UnitX(), ey = Eigen::Vector3f::UnitY(),
                        ez = Eigen::Vector3f::UnitZ();
  // Vertical bars own the node cubes: [z_k - hw, z_{k+1} - hw], the top one up to z_nz + hw.
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j)
      for (int k = 0; k < nz; ++k)
        g.add(node(i, j, k) - hw * ez, node(i, j, k + 1) + (k + 1 == nz ? hw : -hw) * ez, ex);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i < nx; ++i) g.add(node(i, j, k) + hw * ex, node(i + 1, j, k) - hw * ex, ey);
  for (int k = 0; k <= nz; ++k)
    for (int i = 0; i <= nx; ++i)
      for (int j = 0; j < ny; ++j) g.add(node(i, j, k) + hw * ey, node(i, j + 1, k) - hw * ey, ex);
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j)
      for (int k = 0; k <= nz; ++k) g.nodes.push_back(node(i, j, k));
  if (p.layout == TrussLayout::Space) {
    // A brace in every face of every cell, each direction alternating like a checkerboard.
    for (int j = 0; j <= ny; ++j)
      for (int k = 0; k < nz; ++k)
        for (int i = 0; i < nx; ++i) {
          const bool up = (i + j + k) % 2 == 0;
          g.brace(node(i, j, up ? k : k + 1), node(i + 1, j, up ? k + 1 : k), ey);
        }
    for (int i = 0; i <= nx; ++i)
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j) {
          const bool up = (i + j + k) % 2 == 0;
          g.brace(node(i, j, up ? k : k + 1), node(i, j + 1, up ? k + 1 : k), ex);
        }
    for (int k = 0; k <= nz; ++k)
      for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j) {
          const bool up = (i + j + k) % 2 == 0;
          g.brace(node(i, up ? j : j + 1, k), node(i + 1, up ? j + 1 : j, k), ez, ey);
        }
    return;
  }
  if (p.layout != TrussLayout::Crossed) return;
  // Braces in every cell of the four vertical side faces; the direction alternates like a
  // checkerboard so that neighbouring braces meet at shared nodes (a Warren pattern). X bracing:
  // both diagonals of every such cell.
  const bool x = p.braces == BraceStyle::X;
  for (int j : {0, ny})
    for (int k = 0; k < nz; ++k)
      for (int i = 0; i < nx; ++i) {
        const bool up = (i + k) % 2 == 0;
        if (x)
          g.x_brace(node(i, j, k), node(i + 1, j, k + 1), node(i, j, k + 1), node(i + 1, j, k), ey);
        else
          g.brace(node(i, j, up ? k : k + 1), node(i + 1, j, up ? k + 1 : k), ey);
      }
  for (int i : {0, nx})
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const bool up = (j + k) % 2 == 0;
        if (x)
          g.x_brace(node(i, j, k), node(i, j + 1, k + 1), node(i, j, k + 1), node(i, j + 1, k), ex);
        else
          g.brace(node(i, j, up ? k : k + 1), node(i, j + 1, up ? k + 1 : k), ex);
      }
}

// Warren, Pratt and K bridge trusses: two vertical trusses along X in the planes y = -ny L / 2 and
// +ny L / 2, of height nz L, joined by cross beams at every bottom and top node.
void build_bridge(Builder& g) {
  const TrussParams& p = g.p;
  const float L = p.bar_length, hw = 0.5f * p.section.width;
  const int nx = p.cells.x(), ny = p.cells.y(), nz = p.cells.z();
  const auto node = [&](int i, int j, int k) { return g.grid_node(i, j, k); };
  const Eigen::Vector3f ex = Eigen::Vector3f::UnitX(), ey = Eigen::Vector3f::UnitY(),
                        ez = Eigen::Vector3f::UnitZ();
  const auto vertical = [&](int i) { return p.layout != TrussLayout::Warren || i == 0 || i == nx; };
  for (int j : {0, ny}) {
    for (int i = 0; i <= nx; ++i) {
      if (vertical(i)) g.add(node(i, j, 0) - hw * ez, node(i, j, nz) + hw * ez, ex);
      for (int k : {0, nz}) g.nodes.push_back(node(i, j, k));
    }
    // Chords: from a vertical's face, or from the node's centre where no vertical stands.
    for (int k : {0, nz})
      for (int i = 0; i < nx; ++i)
        g.add(node(i, j, k) + (vertical(i) ? hw : 0) * ex, node(i + 1, j, k) - (vertical(i + 1) ? hw : 0) * ex, ey);
  }
  for (int k : {0, nz})
    for (int i = 0; i <= nx; ++i) g.add(node(i, 0, k) + hw * ey, node(i, ny, k) - hw * ey, ex);
  for (int j : {0, ny})
    for (int i = 0; i < nx; ++i) {
      const bool left = 2 * (i + 1) <= nx;  // panel i lies in the left half of the span
      switch (p.layout) {
        case TrussLayout::Warren: {
          const bool up = i % 2 == 0;
          g.brace(node(i, j, up ? 0 : nz), node(i + 1, j, up ? nz : 0), ey);
          break;
        }
        case TrussLayout::Pratt:  // diagonals fall from the outer top node toward mid-span
          g.brace(node(i, j, left ? nz : 0), node(i + 1, j, left ? 0 : nz), ey);
          break;
        default: {  // K: from the mid-height of the panel's inner vertical to the outer one's ends
          const int inner = left ? i + 1 : i, outer = left ? i : i + 1;
          const Eigen::Vector3f mid = 0.5f * (node(inner, j, 0) + node(inner, j, nz));
          g.brace(mid, node(outer, j, nz), ey);
          g.brace(mid, node(outer, j, 0), ey);
        }
      }
    }
}

void build_tower(Builder& g) {
  const TrussParams& p = g.p;
  const float L = p.bar_length, hw = 0.5f * p.section.width;
  const int nz = p.cells.z();
  // Corner m (0..3, counter-clockwise from -x-y) of level k (0..nz). Level 0 is on the ground.
  const auto corner = [&](int k, int m) {
    const float s = 1.0f + (p.tower_taper - 1.0f) * float(k) / float(nz);
    const float hx = 0.5f * s * p.tower_base.x(), hy = 0.5f * s * p.tower_base.y();
    const float sx = (m == 1 || m == 2) ? 1.0f : -1.0f, sy = (m >= 2) ? 1.0f : -1.0f;
    return Eigen::Vector3f(sx * hx, sy * hy, k * L);
  };
  // Legs: straight lines from base to top, split at every level.
  for (int m = 0; m < 4; ++m)
    for (int k = 0; k < nz; ++k) {
      const Eigen::Vector3f outward(corner(0, m).x(), corner(0, m).y(), 0);
      g.add(corner(k, m), corner(k + 1, m), outward);
    }
  // Rings (levels 1..nz; level 0 would lie on the ground) and one brace per face and level.
  // Ring bars stop short of the legs by about a leg's half-diagonal.
  const float ring_trim = hw * 1.5f;
  for (int m = 0; m < 4; ++m) {
    const int m1 = (m + 1) % 4;
    for (int k = 1; k <= nz; ++k) {
      const Eigen::Vector3f a = corner(k, m), b = corner(k, m1), d = (b - a).normalized();
      const Eigen::Vector3f out = d.cross(Eigen::Vector3f::UnitZ());
      g.add(a + ring_trim * d, b - ring_trim * d, out);
    }
    for (int k = 0; k < nz; ++k) {
      const bool up = k % 2 == 0;
      const Eigen::Vector3f n = (corner(k, m1) - corner(k, m)).cross(corner(k + 1, m) - corner(k, m)).normalized();
      if (p.braces == BraceStyle::X)
        g.x_brace(corner(k, m), corner(k + 1, m1), corner(k + 1, m), corner(k, m1), n);
      else
        g.brace(up ? corner(k, m) : corner(k + 1, m), up ? corner(k + 1, m1) : corner(k, m1), n);
    }
    for (int k = 0; k <= nz; ++k) g.nodes.push_back(corner(k, m));
  }
  // Plates rest on the rings: a platform filling the ring of walkway_level, a roof on the top one.
  const auto platform = [&](int k) {
    const Eigen::Vector3f c = corner(k, 2);
    const float mx = c.x() + hw + 0.025f, my = c.y() + hw + 0.025f;
    g.plate(-mx, mx, -my, my, k * L + hw);
  };
  if (p.walkway_level >= 1) platform(p.walkway_level);
  if (p.roof) platform(nz);
}

// Grid and bridge plates: they rest on the bars of their level and overhang the outer bars' faces
// by 25 mm (so that no plate edge is flush with a bar face).
void add_grid_plates(Builder& g) {
  const TrussParams& p = g.p;
  const float L = p.bar_length, hw = 0.5f * p.section.width, over = hw + 0.025f;
  const int nx = p.cells.x(), ny = p.cells.y(), nz = p.cells.z();
  const float x0 = -0.5f * nx * L - over, x1 = 0.5f * nx * L + over;
  const float y_lo = -0.5f * ny * L;
  if (p.walkway_level >= 0) {
    const int jc = (ny - 1) / 2;  // the middle cell along Y
    g.plate(x0, x1, y_lo + jc * L - over, y_lo + (jc + 1) * L + over, hw + p.walkway_level * L + hw);
  }
  if (p.roof) g.plate(x0, x1, y_lo - over, -y_lo + over, hw + nz * L + hw);
}

}  // namespace

Truss generate_truss(const TrussParams& p) {
  validate_truss_params(p, "truss");
  Builder g{p, {}, 1, {}, {}};
  if (p.layout == TrussLayout::Tower) {
    build_tower(g);
  } else {
    if (p.layout == TrussLayout::Warren || p.layout == TrussLayout::Pratt || p.layout == TrussLayout::KTruss)
      build_bridge(g);
    else
      build_grid(g);
    add_grid_plates(g);
  }
  if (p.nodes == NodeType::Ball) {
    const float r = 0.5f * p.ball_diameter * p.section.width;
    for (const Eigen::Vector3f& c : g.nodes) {
      append_ball(g.t.mesh, c, r, g.next_label++);
      g.t.parts.push_back({c, c, r / 1.4143f});  // the clearance check widens by sqrt 2
      ++g.t.balls;
    }
  }
  if (g.t.plates > 0) g.t.mesh.materials.assign(g.t.mesh.triangle_count(), Material::Steel);
  g.t.label_count = g.next_label - 1;
  for (const auto& v : g.t.mesh.vertices) g.t.bounds.extend(v);
  return std::move(g.t);
}

}  // namespace trussseg
