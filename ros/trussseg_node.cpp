// trussseg_node: segments every sensor_msgs/PointCloud2 of a topic and publishes the decisions.
//
// Parameters (private namespace):
//   ~input      topic to subscribe to                       (default /os1_cloud_node/points)
//   ~method     analytical | learned                        (default analytical)
//   ~mode       analytical mode, e.g. improved, hybrid      (default: the config's, else improved)
//   ~config     analytical YAML config file                 (default none)
//   ~model      learned model directory                     (required with method learned)
//   ~threshold  learned decision threshold: pr, roc or a value in [0, 1]   (default pr)
//   ~device     learned inference device: cpu or cuda[:N]   (default cpu)
//   ~points, ~votes   learned samples and passes per scan   (default 0: the model's own)
// Topics published (private namespace):
//   ~segmented  the input cloud with a `pred` UINT8 field (1 = structure): same header and layout
//   ~structure  the structure points only (every input field), unorganized
//   ~faces      visualization_msgs/MarkerArray: the structure points' bar faces (face_markers.hpp),
//               computed only while someone subscribes
//
// The method is built by the same code as the CLI's (cli::make_segmenter), so the node and
// `trussseg segment` give the same decisions for the same settings; the learned methods load the
// same plugin, found next to this executable.
//
// Dropped-message policy: the subscription's queue holds one cloud, and a cloud that arrives while
// one is being segmented replaces the queued one, so the node always works on the newest cloud and
// its latency never grows with the backlog. A cloud that cannot be read (no x field, fields beyond
// point_step, short data, ...) is logged in one line and dropped; the node keeps serving.
#include <ros/ros.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

#include "cloud_conversion.hpp"
#include "face_markers.hpp"
#include "methods.hpp"
#include "trussseg/core/allocator.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/shortest_text.hpp"
#include "trussseg/io/cloud_checks.hpp"

namespace {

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

trussseg::cli::MethodOptions read_method_options(const ros::NodeHandle& pnh) {
  trussseg::cli::MethodOptions o;
  read_param(pnh, "method", o.method);
  read_param(pnh, "mode", o.mode);
  read_param(pnh, "config", o.config);
  read_param(pnh, "model", o.learned.model_dir);
  read_param(pnh, "threshold", o.learned.threshold, true);
  read_param(pnh, "device", o.learned.device);
  read_param(pnh, "points", o.learned.points);
  read_param(pnh, "votes", o.learned.votes);
  if (o.method != "analytical" && o.method != "learned")
    throw trussseg::InputError("~method: '" + o.method + "' is not analytical or learned");
  if (o.learned.points < 0) throw trussseg::InputError("~points: must be >= 0");
  if (o.learned.votes < 0) throw trussseg::InputError("~votes: must be >= 0");
  return o;
}

class SegmentationNode {
 public:
  SegmentationNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& input,
                   trussseg::cli::CloudSegmenter segmenter)
      : segmenter_(std::move(segmenter)) {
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
      trussseg::PointCloud cloud = trussseg::ros_adapter::xyz_from_ros(*msg);
      trussseg::require_valid_points(cloud, "cloud");
      const auto converted = Clock::now();
      const trussseg::cli::CloudDecision decision = segmenter_(cloud);
      const double segment_ms = ms_since(converted);
      const auto published = Clock::now();
      // Subscribers of ~structure alone do not pay for ~segmented's copy, and vice versa.
      if (segmented_.getNumSubscribers() > 0) segmented_.publish(trussseg::ros_adapter::with_pred(*msg, decision.pred));
      if (structure_.getNumSubscribers() > 0)
        structure_.publish(trussseg::ros_adapter::select_points(*msg, decision.pred));
      if (faces_.getNumSubscribers() > 0)
        faces_.publish(trussseg::ros_adapter::face_markers(
            trussseg::segment_faces(cloud.positions(), decision.pred, int(cloud.width), int(cloud.height)), msg->header));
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

  trussseg::cli::CloudSegmenter segmenter_;
  ros::Publisher segmented_, structure_, faces_;
  ros::Subscriber input_;
};

}  // namespace

int main(int argc, char** argv) {
  // One cloud after another of the same size: keep freed buffers (core/allocator.hpp).
  trussseg::retain_freed_memory();
  ros::init(argc, argv, "trussseg");
  ros::NodeHandle nh, pnh("~");
  trussseg::cli::CloudSegmenter segmenter;
  std::string input = "/os1_cloud_node/points";
  try {
    read_param(pnh, "input", input);
    segmenter = trussseg::cli::make_segmenter(read_method_options(pnh));
  } catch (const trussseg::InputError& e) {
    // make_segmenter speaks of the CLI's options (--model, --method learned); here they are the
    // node's parameters of the same names.
    std::string message;
    for (const char* c = e.what(); *c; ++c) {
      const bool option = c[0] == '-' && c[1] == '-';
      message += option ? '~' : *c;
      c += option;
    }
    ROS_FATAL("trussseg_node: %s", message.c_str());
    return 2;
  } catch (const std::exception& e) {
    ROS_FATAL("trussseg_node: internal error: %s", e.what());
    return 1;
  }
  SegmentationNode node(nh, pnh, input, std::move(segmenter));
  ros::spin();
  return 0;
}
