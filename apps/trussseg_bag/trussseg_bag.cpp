// trussseg_bag: a rosbag of labelled scans, so that the node can be tried with `rosbag play` and no
// robot. Either simulates a sequence (the options of `trussseg simulate`) or converts a directory of
// PCD files (e.g. one `trussseg simulate` wrote); every field is kept, so the bag carries the ground
// truth in `label`. A separate program, not a subcommand of `trussseg`, because it links rosbag,
// which the CLI must build without. `trussseg_bag extract BAG -o DIR` goes the other way: a recorded
// bag's clouds of one topic as PCD files, every field kept, for evaluate, tune and train.
#include <CLI/CLI.hpp>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <system_error>

#include "cloud_conversion.hpp"
#include "cli_options.hpp"  // add_out_option, join_names, refuse_signed_unsigned, require_jobs
#include "trussseg/core/error.hpp"
#include "trussseg/core/shortest_text.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/io/pcd_directory.hpp"
#include "trussseg/sim/dataset.hpp"
#include "trussseg/sim/scene_presets.hpp"

namespace {

namespace fs = std::filesystem;

struct Args {
  std::string input;  // a PCD directory; empty: simulate
  std::string bag, topic = "/os1_cloud_node/points", frame_id = "os1_lidar";
  double rate = 10.0, start = 1.0;
  std::string scene = "ortho-test", sensor = "os1-128";
  long long count = 0;
  unsigned long long seed = 0;
  bool unorganized = false;
  int jobs = 0;
};

/// Removes a directory on scope exit (the simulated scans).
struct RemoveOnExit {
  fs::path path;
  ~RemoveOnExit() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

/// ROS time holds unsigned 32-bit seconds: the last of `clouds` stamps must fit.
void check_stamps(const Args& a, std::size_t clouds) {
  const double last = a.start + double(clouds > 0 ? clouds - 1 : 0) / a.rate;
  if (!(last < 4294967295.0))
    throw trussseg::InputError("--start/--rate: cloud " + std::to_string(clouds) + " would be stamped " +
                               trussseg::shortest(last) + " s, beyond ROS time's 2^32 s");
}

void write_bag(const Args& a, const std::vector<fs::path>& files, const fs::path& temporary) {
  auto out = std::make_unique<rosbag::Bag>(temporary.string(), rosbag::bagmode::Write);
  try {
    for (std::size_t i = 0; i < files.size(); ++i) {
      const trussseg::PointCloud cloud = trussseg::read_pcd(files[i]);
      trussseg::ros_adapter::Cloud2 msg = trussseg::ros_adapter::to_ros(cloud, a.frame_id);
      msg.header.seq = static_cast<std::uint32_t>(i);
      msg.header.stamp = ros::Time(a.start + static_cast<double>(i) / a.rate);
      out->write(a.topic, msg.header.stamp, msg);
    }
    out->close();
  } catch (...) {
    // ~Bag closes the file again, which writes its index and, on a full disk, throws from the
    // destructor (std::terminate): the half-written bag is left open until the process exits.
    (void)out.release();
    throw;
  }
}

void run(const Args& a, CLI::App& app) {
  if (a.rate <= 0 || !std::isfinite(a.rate)) throw trussseg::InputError("--rate: must be a positive number of Hz");
  if (a.start < 0 || !std::isfinite(a.start) || a.start > 4e9) throw trussseg::InputError("--start: must be in [0, 4e9] s");
  if (a.topic.empty() || a.topic[0] != '/') throw trussseg::InputError("--topic: '" + a.topic + "' is not a global topic name (/...)");
  const bool simulate = app.count("--count") > 0;
  if (simulate == !a.input.empty())
    throw trussseg::InputError(simulate ? "INPUT: give either a PCD directory or --count, not both"
                                        : "--count: required unless a PCD directory is given");
  // The CLI's writer decides what -o may be (a link is written through, a device refused), before
  // any scan is simulated.
  if (!fs::path(a.bag).has_filename()) throw trussseg::InputError("-o '" + a.bag + "': not a file name");
  const fs::path target = trussseg::output_target(a.bag);
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) throw trussseg::InputError("-o " + a.bag + ": no such directory " + parent.string());
  const std::string name = target.filename().string();
  trussseg::remove_stale_temporaries(parent, [&](const std::string& owner) { return owner == name; });

  RemoveOnExit scans;
  fs::path dir(a.input);
  if (simulate) {
    if (a.count < 1) throw trussseg::InputError("--count: must be at least 1");
    trussseg::cli::require_jobs(a.jobs);
    check_stamps(a, static_cast<std::size_t>(a.count));
    trussseg::DatasetOptions o;
    o.count = static_cast<std::size_t>(a.count);
    o.seed = a.seed;
    o.organized = !a.unorganized;
    o.scene = trussseg::load_scene_spec(a.scene);
    o.sensor = trussseg::load_sensor_model(a.sensor);
    std::optional<tbb::global_control> limit;
    if (a.jobs > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(a.jobs));
    // Named as the writer's temporaries (.NAME.tmp-PID-...): a killed run's scans go with the next run.
    dir = scans.path = parent / ("." + name + ".tmp-" + std::to_string(::getpid()) + "-scans");
    trussseg::generate_dataset(o, dir);
  }
  const auto files = trussseg::list_pcd_files(dir);
  check_stamps(a, files.size());
  trussseg::write_named_file_atomically(a.bag, [&](const fs::path& temporary) { write_bag(a, files, temporary); });
  std::printf("trussseg_bag: %zu clouds on %s into %s\n", files.size(), a.topic.c_str(), a.bag.c_str());
}

/// Runs `body` (parse, then run) with the tool's exit codes: 2 and one line for bad usage or input
/// (`bag()` names the bag of a rosbag error), 1 for an internal error.
template <class Bag, class Body>
int with_exit_codes(CLI::App& app, Bag&& bag, Body&& body) {
  try {
    body();
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "trussseg_bag: error: " << e.what() << " (run '" << app.get_name() << " --help')\n";
    return 2;
  } catch (const trussseg::InputError& e) {
    std::cerr << "trussseg_bag: error: " << e.what() << "\n";
    return 2;
  } catch (const rosbag::BagException& e) {  // an unwritable, unreadable or truncated bag
    std::cerr << "trussseg_bag: error: " << bag() << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "trussseg_bag: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// ---- trussseg_bag extract BAG -o DIR: the PointCloud2 messages of one topic as PCD files

struct ExtractArgs {
  std::string bag, out, topic;  // topic empty: the bag's one PointCloud2 topic
};

/// The topic to extract: the one asked for, which must hold PointCloud2 messages, else the bag's
/// only PointCloud2 topic.
std::string cloud_topic(const rosbag::Bag& bag, const ExtractArgs& a) {
  const std::string type = ros::message_traits::DataType<trussseg::ros_adapter::Cloud2>::value();
  std::vector<std::string> topics;
  bool asked_has_other_type = false;
  for (const rosbag::ConnectionInfo* c : rosbag::View(bag).getConnections()) {
    if (c->datatype == type && std::find(topics.begin(), topics.end(), c->topic) == topics.end())
      topics.push_back(c->topic);
    asked_has_other_type = asked_has_other_type || (c->topic == a.topic && c->datatype != type);
  }
  if (!a.topic.empty()) {
    if (std::find(topics.begin(), topics.end(), a.topic) != topics.end()) return a.topic;
    throw trussseg::InputError("--topic: " + a.bag + " has no " + (asked_has_other_type ? "PointCloud2 " : "") +
                               "messages on " + a.topic + " (PointCloud2 topics: " +
                               (topics.empty() ? "none" : trussseg::cli::join_names(topics)) + ")");
  }
  if (topics.size() == 1) return topics.front();
  throw trussseg::InputError(topics.empty() ? a.bag + ": no PointCloud2 messages"
                                            : "--topic: " + a.bag + " has several PointCloud2 topics (" +
                                                  trussseg::cli::join_names(topics) + "): choose one");
}

void extract(const ExtractArgs& a) {
  std::error_code ec;
  if (!fs::is_regular_file(a.bag, ec)) throw trussseg::InputError(a.bag + ": no such bag file");
  if (fs::exists(a.out, ec) && !fs::is_directory(a.out, ec)) throw trussseg::InputError("-o " + a.out + ": not a directory");
  rosbag::Bag bag(a.bag, rosbag::bagmode::Read);
  const std::string topic = cloud_topic(bag, a);
  fs::create_directories(a.out, ec);
  if (ec) throw trussseg::InputError("-o " + a.out + ": " + ec.message());
  std::size_t n = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(topic))) {
    const auto msg = m.instantiate<trussseg::ros_adapter::Cloud2>();
    char name[32];
    std::snprintf(name, sizeof name, "%05zu.pcd", n);
    try {
      trussseg::write_pcd(trussseg::ros_adapter::from_ros(*msg), fs::path(a.out) / name);  // atomic, each
    } catch (const trussseg::InputError& e) {
      throw trussseg::InputError(a.bag + ": message " + std::to_string(n) + " on " + topic + ": " + e.what());
    }
    ++n;
  }
  std::printf("trussseg_bag: %zu clouds of %s into %s\n", n, topic.c_str(), a.out.c_str());
}

int extract_main(int argc, char** argv) {
  ExtractArgs a;
  CLI::App app{"trussseg_bag extract: the sensor_msgs/PointCloud2 messages of a bag as PCD files DIR/NNNNN.pcd, "
               "every field kept"};
  app.name("trussseg_bag extract");
  app.add_option("BAG", a.bag, "bag file to read")->required();
  trussseg::cli::add_out_option(app, a.out, "output directory")->required();
  app.add_option("--topic", a.topic, "topic of the clouds (default: the bag's one PointCloud2 topic)");
  return with_exit_codes(app, [&] { return a.bag; }, [&] {
    app.parse(argc, argv);
    extract(a);
  });
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "extract") == 0) return extract_main(argc - 1, argv + 1);
  Args a;
  CLI::App app{"trussseg_bag: write labelled scans as a rosbag of sensor_msgs/PointCloud2 (ground truth in `label`); "
               "`trussseg_bag extract BAG -o DIR` reads one back into PCD files"};
  app.name("trussseg_bag");
  app.add_option("INPUT", a.input, "directory of PCD files to convert (instead of simulating)");
  trussseg::cli::add_out_option(app, a.bag, "output bag file", "--bag")->required();
  app.add_option("--topic", a.topic, "topic of the clouds")->capture_default_str();
  app.add_option("--frame-id", a.frame_id, "header.frame_id of the clouds")->capture_default_str();
  app.add_option("--rate", a.rate, "clouds per second of bag time")->capture_default_str();
  app.add_option("--start", a.start, "bag time of the first cloud (s)")->capture_default_str();
  app.add_option("--count", a.count, "simulate this many scans (as `trussseg simulate`)");
  app.add_option("--scene", a.scene, "scene preset (" + trussseg::cli::join_names(trussseg::scene_preset_names()) +
                                         ") or YAML file")->capture_default_str();
  app.add_option("--sensor", a.sensor, "sensor preset or YAML file")->capture_default_str();
  app.add_option("--seed", a.seed, "dataset seed")->capture_default_str();
  app.add_flag("--unorganized", a.unorganized, "drop no-return rays (HEIGHT 1 clouds)");
  app.add_option("--jobs", a.jobs, "simulation threads (0 = all cores)")->capture_default_str();
  trussseg::cli::refuse_signed_unsigned(app);
  return with_exit_codes(app, [&] { return "-o " + a.bag; }, [&] {
    app.parse(argc, argv);
    run(a, app);
  });
}
