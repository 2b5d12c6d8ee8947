#pragma once
// The true faces of a labelled mesh (LabelMode::Face: one label per planar bar face), for scoring
// face instances and face maps against the generator's truth; and a face map drawn as a mesh.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "trussseg/map/face_map.hpp"
#include "trussseg/sim/mesh.hpp"

namespace trussseg {

struct TruthFace {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();  ///< middle of the face's rectangle
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ(); ///< outward, area-weighted over its triangles
  Eigen::Vector3f axis = Eigen::Vector3f::UnitX();   ///< in the plane, along the longer side
  float width = 0, length = 0;                       ///< the vertices' extents across and along the axis
  bool present = false;                              ///< the label has triangles
};

/// Indexed by label (entry 0 and labels without triangles: present = false). The rectangle is the
/// vertices' extent in the face's plane along its principal axes: exact for box, tube and plate
/// faces, the bounding rectangle for others.
std::vector<TruthFace> truth_faces(const TriangleMesh& mesh);

/// Point-to-rectangle distance of p to the face (m).
float distance_to_face(const TruthFace& face, const Eigen::Vector3f& p);

/// Each map face as a rectangle of two triangles labelled with its index + 1, for write_mesh().
TriangleMesh face_map_mesh(std::span<const MapFace> faces);

}  // namespace trussseg
