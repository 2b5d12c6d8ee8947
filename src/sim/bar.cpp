#include "trussseg/sim/bar.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "trussseg/core/error.hpp"

namespace trussseg {

BarProfile parse_bar_profile(const std::string& name, const std::string& what) {
  if (name == "box") return BarProfile::Box;
  if (name == "tube") return BarProfile::Tube;
  if (name == "angle") return BarProfile::Angle;
  if (name == "ibeam") return BarProfile::IBeam;
  if (name == "channel") return BarProfile::Channel;
  throw InputError(what + ": unknown profile '" + name + "' (expected box, tube, angle, ibeam or channel)");
}

LabelMode parse_label_mode(const std::string& name, const std::string& what) {
  if (name == "face") return LabelMode::Face;
  if (name == "bar") return LabelMode::Bar;
  throw InputError(what + ": unknown labelling '" + name + "' (expected face or bar)");
}

const char* to_string(BarProfile p) {
  switch (p) {
    case BarProfile::Box: return "box";
    case BarProfile::Tube: return "tube";
    case BarProfile::Angle: return "angle";
    case BarProfile::IBeam: return "ibeam";
    case BarProfile::Channel: return "channel";
  }
  return "box";
}

const char* to_string(LabelMode m) { return m == LabelMode::Face ? "face" : "bar"; }

namespace {

// Counter-clockwise section outline in the (side, axis x side) frame, centred on the bar axis.
std::vector<Eigen::Vector2f> section_outline(const BarSection& s) {
  const float h = 0.5f * s.width;
  switch (s.profile) {
    case BarProfile::Box:
      return {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
    case BarProfile::Tube: {
      std::vector<Eigen::Vector2f> p;
      const int n = s.tube_sides;
      for (int i = 0; i < n; ++i) {
        const double t = 2.0 * M_PI * i / n;
        p.emplace_back(float(h * std::cos(t)), float(h * std::sin(t)));
      }
      return p;
    }
    case BarProfile::Angle: {
      // The L fills two sides of the width x width square, so the bar's envelope matches a box bar.
      const float t = s.thickness;
      return {{-h, -h}, {h, -h}, {h, -h + t}, {-h + t, -h + t}, {-h + t, h}, {-h, h}};
    }
    case BarProfile::IBeam: {
      // Flanges along the first side direction at +-h, the web across them on the axis.
      const float t = s.thickness, w = 0.5f * s.thickness;
      return {{-h, -h}, {h, -h},     {h, -h + t},  {w, -h + t},  {w, h - t},    {h, h - t},
              {h, h},   {-h, h},     {-h, h - t},  {-w, h - t},  {-w, -h + t},  {-h, -h + t}};
    }
    case BarProfile::Channel: {
      // The web on the -side face, the flanges along the first side direction at +-h.
      const float t = s.thickness;
      return {{-h, -h}, {h, -h}, {h, -h + t}, {-h + t, -h + t}, {-h + t, h - t}, {h, h - t}, {h, h}, {-h, h}};
    }
  }
  return {};
}

double cross2(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& c) {
  return double(b.x() - a.x()) * (c.y() - a.y()) - double(b.y() - a.y()) * (c.x() - a.x());
}

// Triangles (counter-clockwise, as index triples into the outline) covering a simple
// counter-clockwise polygon, by ear clipping. For the outlines that are not star-shaped around
// their vertex 0 (I-beam, channel); box, tube and angle keep their fans.
std::vector<Eigen::Vector3i> ear_clip(const std::vector<Eigen::Vector2f>& p) {
  std::vector<int> idx(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) idx[i] = int(i);
  std::vector<Eigen::Vector3i> tris;
  while (idx.size() > 3) {
    const int n = int(idx.size());
    bool clipped = false;
    for (int i = 0; i < n && !clipped; ++i) {
      const int a = idx[(i + n - 1) % n], b = idx[i], c = idx[(i + 1) % n];
      if (cross2(p[a], p[b], p[c]) <= 0) continue;  // reflex or collinear: no ear
      bool inside = false;
      for (int j : idx) {
        if (j == a || j == b || j == c) continue;
        if (cross2(p[a], p[b], p[j]) >= 0 && cross2(p[b], p[c], p[j]) >= 0 && cross2(p[c], p[a], p[j]) >= 0) {
          inside = true;
          break;
        }
      }
      if (inside) continue;
      tris.emplace_back(a, b, c);
      idx.erase(idx.begin() + i);
      clipped = true;
    }
    if (!clipped) break;  // never for the outlines here (simple polygons)
  }
  if (idx.size() == 3) tris.emplace_back(idx[0], idx[1], idx[2]);
  return tris;
}

}  // namespace

bool profile_has_thickness(BarProfile p) {
  return p == BarProfile::Angle || p == BarProfile::IBeam || p == BarProfile::Channel;
}

std::uint32_t faces_per_bar(const BarSection& s) {
  return static_cast<std::uint32_t>(section_outline(s).size()) + 2;
}

Eigen::Vector3f bar_side(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& hint) {
  const Eigen::Vector3f d = (b - a).normalized();
  for (const Eigen::Vector3f& h : {hint, Eigen::Vector3f(Eigen::Vector3f::UnitY()),
                                   Eigen::Vector3f(Eigen::Vector3f::UnitX())}) {
    const Eigen::Vector3f u = h - h.dot(d) * d;
    if (u.norm() > 1e-3f * h.norm() && u.norm() > 1e-6f) return u.normalized();
  }
  return Eigen::Vector3f::UnitZ();
}

std::uint32_t append_bar_mesh(TriangleMesh& mesh, Bar& bar, LabelMode mode) {
  const std::vector<Eigen::Vector2f> outline = section_outline(bar.section);
  const int n = static_cast<int>(outline.size());
  const Eigen::Vector3f d = (bar.b - bar.a).normalized();
  const Eigen::Vector3f u = bar.side;
  const Eigen::Vector3f v = d.cross(u);  // (u, v, d) right-handed: the outline is CCW seen from +d

  const int base = static_cast<int>(mesh.vertices.size());
  for (const Eigen::Vector3f& end : {bar.a, bar.b})
    for (const auto& p : outline) mesh.vertices.push_back(end + p.x() * u + p.y() * v);
  const auto A = [&](int i) { return base + (i % n); };
  const auto B = [&](int i) { return base + n + (i % n); };

  std::uint32_t label = bar.first_label;
  const auto face_done = [&] {
    if (mode == LabelMode::Face) ++label;
  };
  // Sides: edge i runs from outline[i] to outline[i+1]; (edge x d) points outward.
  for (int i = 0; i < n; ++i) {
    mesh.triangles.emplace_back(A(i), A(i + 1), B(i + 1));
    mesh.triangles.emplace_back(A(i), B(i + 1), B(i));
    mesh.labels.insert(mesh.labels.end(), 2, label);
    face_done();
  }
  // Caps: box, tube and angle outlines are star-shaped around their vertex 0 (the angle's outer
  // corner), so a fan from it covers them exactly; the I-beam's and the channel's are ear-clipped.
  // The cap at b faces +d, the one at a faces -d.
  std::vector<Eigen::Vector3i> cap;
  if (bar.section.profile == BarProfile::IBeam || bar.section.profile == BarProfile::Channel)
    cap = ear_clip(outline);
  else
    for (int i = 1; i + 1 < n; ++i) cap.emplace_back(0, i, i + 1);
  for (const auto& c : cap) {
    mesh.triangles.emplace_back(B(c[0]), B(c[1]), B(c[2]));
    mesh.labels.push_back(label);
  }
  face_done();
  for (const auto& c : cap) {
    mesh.triangles.emplace_back(A(c[0]), A(c[2]), A(c[1]));
    mesh.labels.push_back(label);
  }
  face_done();
  if (mode == LabelMode::Bar) ++label;
  bar.label_count = label - bar.first_label;
  return label;
}

}  // namespace trussseg
