// What trussseg_node adds to the library's segmentation of one cloud, stage by stage, in process
// (no sockets, no scheduler noise): everything the node does for a cloud but segment it.
//
//   bench_node_overhead DIR [--repeat R] [--ouster] [--mode M]
//
// Per cloud of DIR (labelled PCD scans, e.g. `trussseg simulate` output):
//   deserialize  the input message from its wire bytes (roscpp does this before the callback)
//   read         xyz_from_ros + the CLI's point checks
//   segment      the library: the analytical segmenter built by method::make_segmenter (as the node)
//   outputs      with_pred + select_points (views of the input: layouts only)
//   serialize    both outputs to wire bytes, as roscpp's publish() does (the points are copied here)
// overhead = deserialize + read + outputs + serialize; "~segmented only" leaves out ~structure's
// share (the node builds an output only when it has a subscriber). --ouster pads every point to the 48 bytes
// of an Ouster OS1 driver's cloud (x y z intensity t reflectivity ring ambient range), whose copies
// cost more than the simulator's 16-byte points.
#include <ros/serialization.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "cloud_conversion.hpp"
#include "trussseg/method/make_segmenter.hpp"
#include "trussseg/core/allocator.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/eval/report.hpp"
#include "trussseg/io/cloud_checks.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/io/pcd_directory.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

std::vector<std::uint8_t> serialize(const trussseg::ros_adapter::Cloud2& msg) {
  std::vector<std::uint8_t> buf(ros::serialization::serializationLength(msg));
  ros::serialization::OStream out(buf.data(), static_cast<std::uint32_t>(buf.size()));
  ros::serialization::serialize(out, msg);
  return buf;
}

/// The cloud with each point padded to 48 bytes (the extra bytes zero), as an Ouster driver sends.
trussseg::ros_adapter::Cloud2 pad_to_ouster(const trussseg::ros_adapter::Cloud2& in) {
  constexpr std::uint32_t kStep = 48;
  trussseg::ros_adapter::Cloud2 out = in;
  out.point_step = kStep;
  out.row_step = kStep * in.width;
  out.data.assign(std::size_t(out.row_step) * in.height, 0);
  for (std::size_t i = 0; i < std::size_t(in.width) * in.height; ++i)
    std::memcpy(out.data.data() + i * kStep, in.data.data() + i * in.point_step, in.point_step);
  return out;
}

}  // namespace

int main(int argc, char** argv) try {
  trussseg::retain_freed_memory();
  std::string dir;
  int repeat = 3;
  bool ouster = false;
  trussseg::method::MethodSpec method;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) repeat = std::stoi(argv[++i]);
    else if (a == "--mode" && i + 1 < argc) method.analytical.mode = argv[++i];
    else if (a == "--ouster") ouster = true;
    else if (dir.empty() && a[0] != '-') dir = a;
    else {
      std::fprintf(stderr, "usage: bench_node_overhead DIR [--repeat R] [--ouster] [--mode M]\n");
      return 2;
    }
  }
  if (dir.empty()) {
    std::fprintf(stderr, "usage: bench_node_overhead DIR [--repeat R] [--ouster] [--mode M]\n");
    return 2;
  }
  const auto segment = trussseg::method::make_segmenter(method, {"--", true});
  std::vector<std::vector<std::uint8_t>> wire;  // the input clouds as they arrive on the socket
  for (const auto& f : trussseg::list_pcd_files(dir)) {
    auto msg = trussseg::ros_adapter::to_ros(trussseg::read_pcd(f), "os1_lidar");
    wire.push_back(serialize(ouster ? pad_to_ouster(msg) : msg));
  }
  std::vector<double> t_deser, t_read, t_seg, t_out, t_ser, t_over, t_over_seg;
  std::size_t bytes_out = 0;
  for (int r = 0; r < repeat; ++r) {
    for (auto& bytes : wire) {
      const auto t0 = Clock::now();
      trussseg::ros_adapter::Cloud2 msg;
      ros::serialization::IStream in(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
      ros::serialization::deserialize(in, msg);
      const auto t1 = Clock::now();
      trussseg::PointCloud cloud = trussseg::ros_adapter::xyz_from_ros(msg);
      trussseg::require_valid_points(cloud, "cloud");
      const auto t2 = Clock::now();
      const auto decision = segment(cloud);
      const auto t3 = Clock::now();
      const auto segmented = trussseg::ros_adapter::with_pred(msg, decision.pred, decision.score);
      const auto t4 = Clock::now();
      // What roscpp's publish() does with each (its buffer is not zeroed, unlike a std::vector's).
      bytes_out += ros::serialization::serializeMessage(segmented).num_bytes;
      const auto t5 = Clock::now();
      const auto structure = trussseg::ros_adapter::select_points(msg, decision.pred);
      const auto t6 = Clock::now();
      bytes_out += ros::serialization::serializeMessage(structure).num_bytes;
      const auto t7 = Clock::now();
      t_deser.push_back(ms(t0, t1));
      t_read.push_back(ms(t1, t2));
      t_seg.push_back(ms(t2, t3));
      t_out.push_back(ms(t3, t4) + ms(t5, t6));
      t_ser.push_back(ms(t4, t5) + ms(t6, t7));
      t_over.push_back(ms(t0, t2) + ms(t3, t7));
      t_over_seg.push_back(ms(t0, t2) + ms(t3, t5));
    }
  }
  const std::size_t n = t_seg.size();
  std::printf("bench_node_overhead: %zu clouds x %d repeats from %s, %u-byte points, mode %s\n", wire.size(), repeat,
              dir.c_str(), ouster ? 48u : 16u, method.analytical.mode.empty() ? "improved" : method.analytical.mode.c_str());
  std::printf("  input %.2f MB per cloud, outputs %.2f MB per cloud\n", double(wire.empty() ? 0 : wire[0].size()) / 1e6,
              double(bytes_out) / double(n ? n : 1) / 1e6);
  std::printf("  %-26s %8s %8s %8s\n", "stage (ms)", "mean", "median", "p95");
  for (const auto& [name, v] : {std::pair{"deserialize", &t_deser}, {"read", &t_read}, {"segment", &t_seg},
                                {"outputs", &t_out}, {"serialize", &t_ser}, {"overhead", &t_over},
                                {"overhead, ~segmented only", &t_over_seg}}) {
    const auto s = trussseg::summarize_latency(*v);
    std::printf("  %-26s %8.3f %8.3f %8.3f\n", name, s.mean, s.median, s.p95);
  }
  return 0;
} catch (const trussseg::InputError& e) {
  std::fprintf(stderr, "bench_node_overhead: error: %s\n", e.what());
  return 2;
}
