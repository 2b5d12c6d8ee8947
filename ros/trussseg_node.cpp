// trussseg_node: segments every sensor_msgs/PointCloud2 of a topic and publishes the decisions.
//
// Parameters and topics: kUsage below (`trussseg_node --help` prints it).
//
// The parameters become a method::MethodSpec, built by the method library as the CLI's options are
// (method::make_segmenter), so the node and `trussseg segment` give the same decisions for the same
// settings; the learned methods load the same plugin, found next to this executable.
//
// Dropped-message policy: the subscription's queue holds one cloud, and a cloud that arrives while
// one is being segmented replaces the queued one, so the node always works on the newest cloud and
// its latency never grows with the backlog. A cloud that cannot be read (no x field, fields beyond
// point_step, short data, ...) is logged in one line and dropped; the node keeps serving.
#include <ros/package.h>
#include <ros/ros.h>

#include <algorithm>
#include <charconv>
#include <sstream>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "cloud_conversion.hpp"
#include "face_markers.hpp"
#include "trussseg/core/allocator.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/shortest_text.hpp"
#include "trussseg/io/cloud_checks.hpp"
#include "trussseg/io/sensor_metadata.hpp"
#include "trussseg/method/make_segmenter.hpp"

namespace {

const char* const kUsage = R"(usage: trussseg_node [_PARAM:=VALUE ...] [__name:=NAME]
Segments every sensor_msgs/PointCloud2 of a topic into structure and background.

Parameters (private namespace; ros/config/sample.yaml lists them with their defaults):
  ~input      topic to subscribe to                       (default /os1_cloud_node/points)
  ~method     analytical | learned                        (default analytical)
  ~mode       analytical mode, e.g. improved, hybrid      (default: the config's, else improved)
  ~config     analytical YAML config file                 (default none)
  ~no_return  auto | nan | zero: which points are no returns (default auto: NaN and the origin)
  ~pixel_shift_by_row  a list of integers: the clouds are staggered Ouster scans with these row
              shifts (metadata's pixel_shift_by_row, or a pattern: [12, 4, -4, -12]); each is
              destaggered to segment and its decisions published in its own order (default none)
  ~sensor_metadata  an Ouster metadata JSON to read ~pixel_shift_by_row from (default none)
  ~model      learned model directory                     (required with method learned)
  ~threshold  learned decision threshold: pr, roc or a value in [0, 1]   (default pr)
  ~device     learned inference device: cpu or cuda[:N]   (default cpu)
  ~precision  learned matrix products: fp32 or bf16       (default: the model's own)
  ~points, ~votes   learned samples and passes per scan   (default 0: the model's own)
A relative ~config or ~model is looked up in the working directory, then in the package's
directory (rospack find trussseg). An unknown private parameter is warned about.
Topics published (private namespace):
  ~segmented  the input cloud with a `pred` UINT8 field (1 = structure), and a FLOAT32 `score`
              field for a learned method: same header and layout
  ~structure  the structure points only (every input field), unorganized
  ~faces      visualization_msgs/MarkerArray: the structure points' bar faces (face_markers.hpp),
              computed only while someone subscribes
)";

// Every private parameter the node reads; any other is a typo or a leftover, and is warned about.
const char* const kParams[] = {"input", "method", "mode", "config", "no_return", "model", "threshold",
                               "device", "precision", "points", "votes", "pixel_shift_by_row", "sensor_metadata"};

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

std::string type_name(XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return "a boolean";
    case XmlRpc::XmlRpcValue::TypeInt: return "an integer";
    case XmlRpc::XmlRpcValue::TypeDouble: return "a number";
    case XmlRpc::XmlRpcValue::TypeString: return "a string";
    default: return "a list or map";
  }
}

// The parameter server types what it is given (`_points:=abc` is a string, `_threshold:=0.5` a
// number), and NodeHandle::param falls back to the default on a type it did not ask for: each
// parameter is read as it comes and a wrong type refused at start.
void read_param(const ros::NodeHandle& pnh, const std::string& name, std::string& value, bool number_ok = false) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(name, v)) return;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString) value = static_cast<std::string&>(v);
  else if (number_ok && v.getType() == XmlRpc::XmlRpcValue::TypeDouble) value = trussseg::shortest(static_cast<double&>(v));
  else if (number_ok && v.getType() == XmlRpc::XmlRpcValue::TypeInt) value = std::to_string(static_cast<int&>(v));
  else throw trussseg::InputError("~" + name + ": must be a " + (number_ok ? "string or a number" : "string") + ", got " + type_name(v));
}

void read_param(const ros::NodeHandle& pnh, const std::string& name, int& value) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(name, v)) return;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeInt)
    throw trussseg::InputError("~" + name + ": must be an integer, got " + type_name(v));
  value = static_cast<int&>(v);
}

// A list parameter, or a string of one ("[6, 2, -2, -6]" or "6,2,-2,-6"): roscpp types a
// command-line `_name:=[...]` as a string.
void read_param(const ros::NodeHandle& pnh, const std::string& name, std::vector<int>& value) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(name, v)) return;
  const std::string refused = "~" + name + ": must be a list of integers, got ";
  value.clear();
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
    std::string text = static_cast<std::string&>(v);
    for (char& c : text) c = (c == '[' || c == ']' || c == ',') ? ' ' : c;
    std::istringstream in(text);
    std::string item;
    while (in >> item) {
      int x = 0;
      const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), x);
      if (ec != std::errc() || end != item.data() + item.size()) throw trussseg::InputError(refused + "'" + item + "'");
      value.push_back(x);
    }
    return;
  }
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray) throw trussseg::InputError(refused + type_name(v));
  for (int i = 0; i < v.size(); ++i) {
    if (v[i].getType() != XmlRpc::XmlRpcValue::TypeInt) throw trussseg::InputError(refused + "an item that is " + type_name(v[i]));
    value.push_back(static_cast<int&>(v[i]));
  }
}

// A relative path that is not in the working directory (roslaunch runs nodes in ROS_HOME) but is
// in the package's directory, as the package's path; any other path as given.
std::string in_package(const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute() || std::filesystem::exists(path)) return path;
  const std::string package = ros::package::getPath("trussseg");
  if (package.empty() || !std::filesystem::exists(std::filesystem::path(package) / path)) return path;
  return (std::filesystem::path(package) / path).string();
}

// One warning per private parameter that the node does not read (a typo such as ~moed, or one left
// on the server by another run): it would otherwise be ignored without a word.
void warn_unknown_params(const ros::NodeHandle& pnh) {
  std::vector<std::string> names;
  if (!ros::param::getParamNames(names)) return;
  const std::string prefix = pnh.getNamespace() + "/";
  std::set<std::string> unknown;
  for (const auto& name : names) {
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string key = name.substr(prefix.size(), name.find('/', prefix.size()) - prefix.size());
    if (std::find(std::begin(kParams), std::end(kParams), key) == std::end(kParams)) unknown.insert(key);
  }
  for (const auto& key : unknown)
    ROS_WARN("trussseg_node: unknown parameter ~%s ignored (trussseg_node --help lists the parameters)", key.c_str());
}

// How the node spells the method spec's fields in messages: its private parameters.
const trussseg::method::FieldNames kParamNames{"~"};

// The node's parameters as the method library's spec; the library checks how they go together.
trussseg::method::MethodSpec read_method_spec(const ros::NodeHandle& pnh) {
  trussseg::method::MethodSpec s;
  std::string method = "analytical", no_return = "auto";
  read_param(pnh, "method", method);
  read_param(pnh, "mode", s.analytical.mode);
  read_param(pnh, "config", s.analytical.config);
  read_param(pnh, "no_return", no_return);
  read_param(pnh, "model", s.learned.model_dir);
  read_param(pnh, "threshold", s.learned.threshold, true);
  read_param(pnh, "device", s.learned.device);
  read_param(pnh, "points", s.learned.points);
  read_param(pnh, "votes", s.learned.votes);
  read_param(pnh, "precision", s.learned.precision);
  read_param(pnh, "pixel_shift_by_row", s.pixel_shift_by_row);
  std::string metadata;
  read_param(pnh, "sensor_metadata", metadata);
  if (!metadata.empty()) {
    if (!s.pixel_shift_by_row.empty()) throw trussseg::InputError("~sensor_metadata: not with ~pixel_shift_by_row (one source of shifts)");
    s.pixel_shift_by_row = trussseg::read_pixel_shift_by_row(in_package(metadata));
  }
  s.analytical.config = in_package(s.analytical.config);
  s.learned.model_dir = in_package(s.learned.model_dir);
  try {
    s.method = trussseg::method::parse_method(method);
    s.no_return = trussseg::parse_no_return(no_return);
  } catch (const trussseg::InputError& e) {
    throw trussseg::InputError(trussseg::method::spelled(e.what(), kParamNames));
  }
  if (s.learned.points < 0) throw trussseg::InputError("~points: must be >= 0");
  if (s.learned.votes < 0) throw trussseg::InputError("~votes: must be >= 0");
  return s;
}

class SegmentationNode {
 public:
  SegmentationNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& input,
                   trussseg::method::CloudSegmenter segmenter, bool with_range, std::vector<int> shifts)
      : segmenter_(std::move(segmenter)), with_range_(with_range), shifts_(std::move(shifts)) {
    segmented_ = pnh.advertise<trussseg::ros_adapter::Cloud2>("segmented", 1);
    structure_ = pnh.advertise<trussseg::ros_adapter::Cloud2>("structure", 1);
    faces_ = pnh.advertise<trussseg::ros_adapter::MarkerArray>("faces", 1);
    // Queue size 1: the newest cloud replaces a waiting one (see the file comment). No Nagle delay:
    // a cloud is one large write, and waiting for more would only add latency.
    input_ = nh.subscribe(input, 1, &SegmentationNode::on_cloud, this, ros::TransportHints().tcpNoDelay());
    ROS_INFO("trussseg_node: segmenting %s into %s and %s", input_.getTopic().c_str(), segmented_.getTopic().c_str(),
             structure_.getTopic().c_str());
  }

 private:
  void on_cloud(const trussseg::ros_adapter::Cloud2ConstPtr& msg) {
    const auto start = Clock::now();
    try {
      trussseg::PointCloud cloud = trussseg::ros_adapter::xyz_from_ros(*msg, with_range_);
      trussseg::require_valid_points(cloud, "cloud");
      const auto converted = Clock::now();
      const trussseg::method::CloudDecision decision = segmenter_(cloud);
      const double segment_ms = ms_since(converted);
      const auto published = Clock::now();
      // Subscribers of ~structure alone do not pay for ~segmented's copy, and vice versa.
      if (segmented_.getNumSubscribers() > 0)
        segmented_.publish(trussseg::ros_adapter::with_pred(*msg, decision.pred, decision.score));
      if (structure_.getNumSubscribers() > 0)
        structure_.publish(trussseg::ros_adapter::select_points(*msg, decision.pred));
      if (faces_.getNumSubscribers() > 0) publish_faces(cloud, decision.pred, msg->header);
      ROS_DEBUG("trussseg_node: cloud seq %u (%u x %u): %.2f ms (read %.2f, segment %.2f, publish %.2f)",
                msg->header.seq, msg->width, msg->height, ms_since(start),
                std::chrono::duration<double, std::milli>(converted - start).count(), segment_ms,
                ms_since(published));
    } catch (const trussseg::InputError& e) {
      ROS_WARN("trussseg_node: dropped cloud seq %u from %s: %s", msg->header.seq, input_.getTopic().c_str(), e.what());
    } catch (const std::bad_alloc&) {
      ROS_ERROR("trussseg_node: dropped cloud seq %u: out of memory", msg->header.seq);
    } catch (const std::exception& e) {  // a bug (please report it); the next cloud may still be served
      ROS_ERROR("trussseg_node: dropped cloud seq %u: internal error: %s", msg->header.seq, e.what());
    }
  }

  void publish_faces(const trussseg::PointCloud& cloud, const std::vector<std::uint8_t>& pred,
                     const trussseg::ros_adapter::Header& header) {
    trussseg::FaceInstancesConfig config;
    config.pixel_shift_by_row = shifts_;  // faces grow over grid neighbourhoods: destaggered ones
    faces_.publish(trussseg::ros_adapter::face_markers(
        trussseg::segment_faces(cloud.positions(), pred, int(cloud.width), int(cloud.height), config), header));
  }

  trussseg::method::CloudSegmenter segmenter_;
  bool with_range_;  ///< read the range field too (~no_return zero)
  std::vector<int> shifts_;  ///< ~pixel_shift_by_row (empty: destaggered clouds)
  ros::Publisher segmented_, structure_, faces_;
  ros::Subscriber input_;
};

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::fputs(kUsage, stdout);
      return 0;
    }
  // One cloud after another of the same size: keep freed buffers (core/allocator.hpp).
  trussseg::retain_freed_memory();
  ros::init(argc, argv, "trussseg");
  ros::NodeHandle nh, pnh("~");
  trussseg::method::CloudSegmenter segmenter;
  std::string input = "/os1_cloud_node/points";
  bool with_range = false;
  std::vector<int> shifts;
  try {
    read_param(pnh, "input", input);
    warn_unknown_params(pnh);
    const trussseg::method::MethodSpec spec = read_method_spec(pnh);
    with_range = spec.no_return == trussseg::NoReturn::Zero;
    shifts = spec.pixel_shift_by_row;
    segmenter = trussseg::method::make_segmenter(spec, kParamNames);
    ROS_INFO("trussseg_node: method %s, no returns %s%s", trussseg::method::method_variant(spec).c_str(),
             trussseg::to_string(spec.no_return),
             shifts.empty() ? "" : (", destaggering with " + std::to_string(shifts.size()) + " row shifts").c_str());
  } catch (const trussseg::InputError& e) {
    ROS_FATAL("trussseg_node: %s", e.what());
    return 2;
  } catch (const std::exception& e) {
    ROS_FATAL("trussseg_node: internal error: %s", e.what());
    return 1;
  }
  SegmentationNode node(nh, pnh, input, std::move(segmenter), with_range, std::move(shifts));
  ros::spin();
  return 0;
}
