#pragma once
// ~faces: the face instances of a cloud as rviz markers, one flat box (CUBE) per face.
#include "cloud_conversion.hpp"  // MessageAllocator first: the message headers need its rebind

#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>

#include "trussseg/faces/face_instances.hpp"

namespace trussseg::ros_adapter {

using Header = std_msgs::Header_<MessageAllocator<void>>;
using Marker = visualization_msgs::Marker_<MessageAllocator<void>>;
using MarkerArray = visualization_msgs::MarkerArray_<MessageAllocator<void>>;

/// A DELETEALL marker (the previous cloud's faces go), then one CUBE per face in the cloud's
/// frame: centred on the face, x along its axis (length seen), y across (width), z its normal
/// (1 cm thick), coloured by bar; namespace "faces", id = face index + 1.
MarkerArray face_markers(const FaceInstances& faces, const Header& header);

}  // namespace trussseg::ros_adapter
