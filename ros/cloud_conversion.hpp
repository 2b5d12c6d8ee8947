#pragma once
// sensor_msgs/PointCloud2 <-> trussseg::PointCloud, for the ROS node and the bag writer. Only
// conversion lives here; segmentation is the method library's (method::make_segmenter).
//
// A PointCloud2 is point-major (each point's fields side by side, point_step bytes apart, rows
// row_step bytes apart); a trussseg::PointCloud is field-major. Reading copies x, y and z alone
// (what every method needs); writing the node's outputs copies each input point's bytes whole, so
// every field the sensor sent (intensity, ring, time, ...) reaches the subscribers unchanged.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>
#include <utility>

#include "trussseg/core/point_cloud.hpp"

namespace trussseg::ros_adapter {

/// ROS Noetic's generated message headers name std::allocator<void>::rebind, which C++20 removed
/// (the project is C++20), so the adapters use the messages with this allocator, which still has
/// it. Only the C++ type changes: the wire format, the topic type and its MD5 sum are the same,
/// and roscpp, rosbag and the serializers are templates over the message type.
///
/// It also leaves the elements of resize() uninitialized (default-, not value-initialized): every
/// resize of a cloud's bytes here (and in roscpp's deserializer) is followed by writing all of
/// them, and zeroing megabytes first would double the memory traffic of each cloud.
template <class T>
struct MessageAllocator : std::allocator<T> {
  MessageAllocator() noexcept = default;
  template <class U>
  MessageAllocator(const MessageAllocator<U>&) noexcept {}
  template <class U>
  struct rebind {
    using other = MessageAllocator<U>;
  };
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

}  // namespace trussseg::ros_adapter

#include <sensor_msgs/PointCloud2.h>

namespace trussseg::ros_adapter {

using Cloud2 = sensor_msgs::PointCloud2_<MessageAllocator<void>>;
using Cloud2ConstPtr = boost::shared_ptr<const Cloud2>;
using PointField = sensor_msgs::PointField_<MessageAllocator<void>>;

/// The cloud's x, y and z as F4 fields (FLOAT64 coordinates are rounded to float), WIDTH x HEIGHT
/// kept, so organized clouds stay organized. Throws InputError with a one-line reason for a cloud
/// that cannot be read: a missing or non-float x/y/z, a field outside point_step, row_step shorter
/// than width * point_step, data shorter than height * row_step, big-endian data.
/// With `with_range`, a `range` field of the message (any numeric type) comes along as F4, for
/// the no-return rule that reads it (NoReturn::Zero).
PointCloud xyz_from_ros(const Cloud2& msg, bool with_range = false);

/// An output cloud made of an input cloud's points: its layout, and what to take from the input.
/// roscpp publishes it as a sensor_msgs/PointCloud2 (the traits below) and serializes it straight
/// from the input's bytes, so each output point is written once, into the socket buffer, instead
/// of into a message first and then copied into that buffer. The input and pred must outlive it.
struct CloudView {
  const Cloud2* input = nullptr;
  std::span<const std::uint8_t> pred;
  Cloud2::_fields_type fields;      ///< the output's fields
  std::uint32_t width = 0, height = 0, point_step = 0;
  bool selected_only = false;       ///< only the points whose pred is non-zero (else every point)
  std::int64_t pred_offset = -1;    ///< write pred at this byte of each output point (-1: no)
  std::span<const float> score;     ///< per input point (with_pred of a method with scores)
  std::int64_t score_offset = -1;   ///< write score (FLOAT32) at this byte of each output point (-1: no)
  std::size_t data_size() const { return std::size_t(width) * height * point_step; }
  /// Writes the output's data_size() bytes of points to `out`.
  void write_points(std::uint8_t* out) const;
};

/// The input cloud with a `pred` UINT8 field (1 structure, 0 background) for every point: same
/// header, width and height; the other fields keep their bytes. An input `pred` field of one UINT8
/// is overwritten in place, else the field is appended to each point (point_step grows by one).
/// Throws InputError for a cloud xyz_from_ros refuses or a pred.size() other than width * height.
/// With `score` (one per point: a learned method's), a FLOAT32 `score` field too, the same way.
CloudView with_pred(const Cloud2& msg, std::span<const std::uint8_t> pred, std::span<const float> score = {});

/// The points whose pred is non-zero, every field kept, as an unorganized cloud (height 1) with
/// the input's header.
CloudView select_points(const Cloud2& msg, std::span<const std::uint8_t> pred);

/// The view as a message of its own (for tests and tools; the node publishes views).
Cloud2 to_message(const CloudView& view);

/// Every field of the message as a PCD field (same name, type and count, in message order; fields
/// without a name are padding and dropped), WIDTH x HEIGHT kept: a recorded cloud as a PCD file.
/// Throws InputError for a cloud xyz_from_ros's layout checks refuse or two fields of one name.
PointCloud from_ros(const Cloud2& msg);

/// Every field of `cloud` as a PointCloud2 (little-endian, dense rows, PCD field order), e.g. a
/// simulated scan with its `label`. Throws InputError for what PointCloud2 cannot hold (64-bit
/// integers). is_dense is true when no point has a NaN coordinate.
Cloud2 to_ros(const PointCloud& cloud, const std::string& frame_id);

}  // namespace trussseg::ros_adapter

// roscpp's view of a CloudView: a sensor_msgs/PointCloud2 (same type name, MD5 sum and definition,
// so it goes to a PointCloud2 publisher), serialized field by field as the generated serializer
// does, with the point bytes written by CloudView::write_points.
namespace ros::message_traits {
template <>
struct MD5Sum<trussseg::ros_adapter::CloudView> {
  static const char* value() { return MD5Sum<trussseg::ros_adapter::Cloud2>::value(); }
  static const char* value(const trussseg::ros_adapter::CloudView&) { return value(); }
};
template <>
struct DataType<trussseg::ros_adapter::CloudView> {
  static const char* value() { return DataType<trussseg::ros_adapter::Cloud2>::value(); }
  static const char* value(const trussseg::ros_adapter::CloudView&) { return value(); }
};
template <>
struct Definition<trussseg::ros_adapter::CloudView> {
  static const char* value() { return Definition<trussseg::ros_adapter::Cloud2>::value(); }
  static const char* value(const trussseg::ros_adapter::CloudView&) { return value(); }
};
}  // namespace ros::message_traits

namespace ros::serialization {
template <>
struct Serializer<trussseg::ros_adapter::CloudView> {
  template <typename Stream>
  static void write(Stream& stream, const trussseg::ros_adapter::CloudView& v) {
    stream.next(v.input->header);
    stream.next(v.height);
    stream.next(v.width);
    stream.next(v.fields);
    stream.next(std::uint8_t{0});  // is_bigendian
    stream.next(v.point_step);
    stream.next(static_cast<std::uint32_t>(std::size_t(v.point_step) * v.width));  // row_step
    const auto size = static_cast<std::uint32_t>(v.data_size());
    stream.next(size);
    if (size) v.write_points(stream.advance(size));
    stream.next(v.input->is_dense);
  }
  static std::uint32_t serializedLength(const trussseg::ros_adapter::CloudView& v) {
    return serializationLength(v.input->header) + 8 + serializationLength(v.fields) + 1 + 8 + 4 +
           static_cast<std::uint32_t>(v.data_size()) + 1;
  }
};
}  // namespace ros::serialization
