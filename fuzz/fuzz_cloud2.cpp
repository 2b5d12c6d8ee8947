// libFuzzer target for the sensor_msgs/PointCloud2 conversion of the ROS node: a message built from
// the input bytes (layout, fields, data) through xyz_from_ros, with_pred and select_points. A cloud
// that cannot be read must end in InputError; anything else (another exception, a sanitizer report,
// a read outside the data, a timeout) is a finding. A cloud that reads must give width * height
// points and outputs of the sizes they announce.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "cloud_conversion.hpp"
#include "trussseg/core/error.hpp"

namespace {

namespace ra = trussseg::ros_adapter;

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_cloud2 finding: %s\n", what);
  std::abort();
}

/// Reads the input front to back; past its end every value is 0.
struct Bytes {
  const std::uint8_t* p;
  std::size_t n;
  template <class T>
  T take() {
    T v{};
    const std::size_t k = std::min(n, sizeof(T));
    std::memcpy(&v, p, k);
    p += k;
    n -= k;
    return v;
  }
};

// Names the conversion looks for, and two it must ignore.
const char* const kNames[] = {"x", "y", "z", "pred", "intensity", "label", "", "xx"};

/// The message: 12 bytes of layout (width and height small, so that a cloud stays small), up to 8
/// fields of 4 bytes each (name, datatype, offset, count), the rest is the data.
ra::Cloud2 message(Bytes& b) {
  ra::Cloud2 msg;
  msg.width = b.take<std::uint8_t>();
  msg.height = b.take<std::uint8_t>() % 16;
  msg.point_step = b.take<std::uint16_t>() % 512;
  msg.row_step = b.take<std::uint32_t>();
  if (msg.row_step > (1u << 20)) msg.row_step = msg.width * msg.point_step + msg.row_step % 64;
  const std::uint8_t flags = b.take<std::uint8_t>();
  msg.is_bigendian = flags & 1;
  msg.is_dense = flags & 2;
  const int fields = b.take<std::uint8_t>() % 9;
  b.take<std::uint16_t>();
  for (int i = 0; i < fields; ++i) {
    ra::PointField f;
    const char* name = kNames[b.take<std::uint8_t>() % 8];
    f.name.assign(name, name + std::strlen(name));
    f.datatype = b.take<std::uint8_t>() % 10;
    f.offset = b.take<std::uint8_t>();
    f.count = b.take<std::uint8_t>() % 4;
    msg.fields.push_back(f);
  }
  msg.data.assign(b.p, b.p + b.n);
  return msg;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes b{data, size};
  const ra::Cloud2 msg = message(b);
  trussseg::PointCloud cloud;
  try {
    cloud = ra::xyz_from_ros(msg);
  } catch (const trussseg::InputError&) {
    return 0;
  }
  if (cloud.size() != std::size_t(msg.width) * msg.height) finding("xyz_from_ros: not width * height points");
  (void)cloud.positions();
  // A prediction per point, from the data's bytes; then one too short, which must be refused.
  std::vector<std::uint8_t> pred(cloud.size());
  for (std::size_t i = 0; i < pred.size(); ++i) pred[i] = i < msg.data.size() ? msg.data[i] & 1 : 0;
  for (const bool selected : {false, true}) {
    const ra::CloudView v = selected ? ra::select_points(msg, pred) : ra::with_pred(msg, pred);
    const ra::Cloud2 out = ra::to_message(v);
    if (out.data.size() != v.data_size()) finding("a view's message has another size than it announces");
  }
  if (!pred.empty()) {
    pred.pop_back();
    try {
      (void)ra::with_pred(msg, pred);
      finding("with_pred accepted a pred of the wrong size");
    } catch (const trussseg::InputError&) {
    }
  }
  return 0;
}
