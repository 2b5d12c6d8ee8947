#include "face_markers.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace trussseg::ros_adapter {

MarkerArray face_markers(const FaceInstances& faces, const Header& header) {
  MarkerArray out;
  Marker clear;
  clear.header = header;
  clear.ns = "faces";
  clear.action = Marker::DELETEALL;
  out.markers.push_back(clear);
  for (std::size_t i = 0; i < faces.faces.size(); ++i) {
    const Face& f = faces.faces[i];
    Marker m;
    m.header = header;
    m.ns = "faces";
    m.id = int(i + 1);
    m.type = Marker::CUBE;
    m.action = Marker::ADD;
    m.pose.position.x = f.centre.x(), m.pose.position.y = f.centre.y(), m.pose.position.z = f.centre.z();
    Eigen::Matrix3f frame;
    frame << f.axis, f.across(), f.normal;  // right-handed: axis x across = normal
    const Eigen::Quaternionf q(frame);
    m.pose.orientation.w = q.w(), m.pose.orientation.x = q.x(), m.pose.orientation.y = q.y(), m.pose.orientation.z = q.z();
    m.scale.x = std::max(f.length, 0.01f), m.scale.y = std::max(f.width, 0.01f), m.scale.z = 0.01;
    // Golden-ratio hues by bar, so that neighbouring bars differ.
    const float h = std::fmod(0.618034f * float(std::max(f.bar, 0)), 1.0f);
    m.color.r = 0.5f + 0.5f * std::cos(6.2831853f * h);
    m.color.g = 0.5f + 0.5f * std::cos(6.2831853f * (h - 1.0f / 3));
    m.color.b = 0.5f + 0.5f * std::cos(6.2831853f * (h - 2.0f / 3));
    m.color.a = 0.9f;
    out.markers.push_back(m);
  }
  return out;
}

}  // namespace trussseg::ros_adapter
