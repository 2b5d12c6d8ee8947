#include "trussseg/sim/face_truth.hpp"

#include <Eigen/Eigenvalues>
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
    // Principal in-plane axis of the distinct vertices (a rectangle's four corners: its axes; the
    // six corners of its two triangles weigh one diagonal twice and tilt the axis).
    std::sort(verts[l].begin(), verts[l].end());
    verts[l].erase(std::unique(verts[l].begin(), verts[l].end()), verts[l].end());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto v : verts[l]) mean += mesh.vertices[std::size_t(v)].cast<double>();
    mean /= double(verts[l].size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    const Eigen::Vector3d n = f.normal.cast<double>();
    for (const auto v : verts[l]) {
      Eigen::Vector3d d = mesh.vertices[std::size_t(v)].cast<double>() - mean;
      d -= n * n.dot(d);
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    f.axis = eig.eigenvectors().col(2).cast<float>().normalized();
    const Eigen::Vector3f across = f.normal.cross(f.axis);
    float lo_a = INFINITY, hi_a = -INFINITY, lo_b = INFINITY, hi_b = -INFINITY;
    for (const auto v : verts[l]) {
      const Eigen::Vector3f d = mesh.vertices[std::size_t(v)] - mean.cast<float>();
      lo_a = std::min(lo_a, f.axis.dot(d)), hi_a = std::max(hi_a, f.axis.dot(d));
      lo_b = std::min(lo_b, across.dot(d)), hi_b = std::max(hi_b, across.dot(d));
    }
    f.length = hi_a - lo_a;
    f.width = hi_b - lo_b;
    f.centre = mean.cast<float>() + f.axis * (0.5f * (lo_a + hi_a)) + across * (0.5f * (lo_b + hi_b));
    if (f.width > f.length) {  // a short face (an end cap): the longer side is the axis
      std::swap(f.width, f.length);
      f.axis = across;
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
