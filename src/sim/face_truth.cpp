#include "trussseg/sim/face_truth.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace trussseg {

std::vector<TruthFace> truth_faces(const TriangleMesh& mesh) {
  std::uint32_t labels = 0;
  for (const auto l : mesh.labels) labels = std::max(labels, l);
  std::vector<TruthFace> out(std::size_t(labels) + 1);
  std::vector<std::vector<std::int32_t>> verts(out.size());
  std::vector<Eigen::Vector3d> area_normal(out.size(), Eigen::Vector3d::Zero());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const std::uint32_t l = mesh.labels[t];
    if (l == 0) continue;
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d a = mesh.vertices[std::size_t(tri[0])].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[std::size_t(tri[1])].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[std::size_t(tri[2])].cast<double>();
    area_normal[l] += (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) verts[l].push_back(tri[k]);
  }
  for (std::size_t l = 1; l < out.size(); ++l) {
    if (verts[l].empty() || area_normal[l].norm() == 0) continue;
    TruthFace& f = out[l];
    f.present = true;
    f.normal = area_normal[l].normalized().cast<float>();
    // The rectangle: of the directions between consecutive vertices (the mesh builders list a
    // face's corners in order), the one whose bounding
    // rectangle is smallest (a rectangle's own sides; a principal axis is arbitrary for a square).
    std::sort(verts[l].begin(), verts[l].end());
    verts[l].erase(std::unique(verts[l].begin(), verts[l].end()), verts[l].end());
    float best_area = INFINITY;
    for (std::size_t k = 0; k + 1 < verts[l].size(); ++k) {
      Eigen::Vector3f axis = mesh.vertices[std::size_t(verts[l][k + 1])] - mesh.vertices[std::size_t(verts[l][k])];
      axis -= f.normal * f.normal.dot(axis);
      if (axis.norm() < 1e-6f) continue;
      axis.normalize();
      const Eigen::Vector3f across = f.normal.cross(axis);
      float lo_a = INFINITY, hi_a = -INFINITY, lo_b = INFINITY, hi_b = -INFINITY;
      for (const auto v : verts[l]) {
        const Eigen::Vector3f& p = mesh.vertices[std::size_t(v)];
        lo_a = std::min(lo_a, axis.dot(p)), hi_a = std::max(hi_a, axis.dot(p));
        lo_b = std::min(lo_b, across.dot(p)), hi_b = std::max(hi_b, across.dot(p));
      }
      if ((hi_a - lo_a) * (hi_b - lo_b) >= best_area) continue;
      best_area = (hi_a - lo_a) * (hi_b - lo_b);
      f.axis = axis, f.length = hi_a - lo_a, f.width = hi_b - lo_b;
      const float depth = f.normal.dot(mesh.vertices[std::size_t(verts[l][0])]);
      f.centre = axis * (0.5f * (lo_a + hi_a)) + across * (0.5f * (lo_b + hi_b)) + f.normal * depth;
    }
    if (f.width > f.length) {  // a short face (an end cap): the longer side is the axis
      std::swap(f.width, f.length);
      f.axis = f.normal.cross(f.axis);
    }
  }
  return out;
}

float distance_to_face(const TruthFace& f, const Eigen::Vector3f& p) {
  const Eigen::Vector3f d = p - f.centre;
  const Eigen::Vector3f across = f.normal.cross(f.axis);
  const float a = std::clamp(f.axis.dot(d), -0.5f * f.length, 0.5f * f.length);
  const float b = std::clamp(across.dot(d), -0.5f * f.width, 0.5f * f.width);
  return (d - a * f.axis - b * across).norm();
}

TriangleMesh face_map_mesh(std::span<const MapFace> faces) {
  TriangleMesh mesh;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const MapFace& f = faces[i];
    const Eigen::Vector3f a = 0.5f * f.length * f.axis, b = 0.5f * f.width * f.normal.cross(f.axis);
    const int v = int(mesh.vertices.size());
    const Eigen::Vector3f corners[4] = {f.centre - a - b, f.centre + a - b, f.centre + a + b, f.centre - a + b};
    mesh.vertices.insert(mesh.vertices.end(), corners, corners + 4);
    // Counter-clockwise seen from the normal's side: the side the sensors saw.
    mesh.triangles.emplace_back(v, v + 1, v + 2);
    mesh.triangles.emplace_back(v, v + 2, v + 3);
    mesh.labels.insert(mesh.labels.end(), 2, std::uint32_t(i + 1));
  }
  return mesh;
}

}  // namespace trussseg
