#pragma once
// Helpers of the truss tests: a grid's parameters and the checks of closed, labelled meshes.
#include <Eigen/Geometry>
#include <map>
#include <vector>

#include "trussseg/sim/truss.hpp"

namespace trussseg::test {


inline TrussParams grid(TrussLayout layout, int nx, int ny, int nz) {
  TrussParams p;
  p.layout = layout;
  p.cells = {nx, ny, nz};
  return p;
}

// Triangles of one label as a separate mesh (sharing the vertex array).
inline std::vector<Eigen::Vector3i> triangles_with_label(const TriangleMesh& m, std::uint32_t label) {
  std::vector<Eigen::Vector3i> out;
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    if (m.labels[t] == label) out.push_back(m.triangles[t]);
  return out;
}

// Closed, consistently oriented: every directed edge is matched by its reverse exactly once.
inline bool closed_and_consistent(const std::vector<Eigen::Vector3i>& tris) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, n] : edges) {
    if (n != 1) return false;
    auto r = edges.find({e.second, e.first});
    if (r == edges.end() || r->second != 1) return false;
  }
  return true;
}

inline double signed_volume(const TriangleMesh& m, const std::vector<Eigen::Vector3i>& tris) {
  double v = 0;
  for (const auto& t : tris)
    v += m.vertices[t[0]].cast<double>().dot(m.vertices[t[1]].cast<double>().cross(m.vertices[t[2]].cast<double>()));
  return v / 6.0;
}

}  // namespace trussseg::test
