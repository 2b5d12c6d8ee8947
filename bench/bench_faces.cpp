// Face instances and the face map against the generator's truth, with the instance step's and the
// map's cost. Run under `taskset -c 0` for one-core numbers (the instance step runs on one thread).
//
//   bench_faces scans --scene S [--mask truth|improved] [--limit N] DIR...
//   bench_faces map   --scene S [--mask truth|improved] [--limit N] DIR...
//   --set KEY=VALUE: a parameter of FaceInstancesConfig or FaceMapConfig (set_parameter below).
//
// DIR: simulated worlds of scene preset S (fields x y z label in LabelMode::Face, poses.csv). The
// truth is the scene rebuilt from S and each scan's scene seed: its faces' planes and rectangles
// (truth_faces) and each point's face label.
// scans: per scan, the true faces with >= 50 points matched at point IoU >= 0.5 (match_faces),
//   the normal error (deg) and width error (cm) of the matched ones, the instance step's time.
// Times are this thread's processor time (the instance step and the segmenter run on one thread).
// map: per DIR, its first N scans fused into one map (FaceMap); every true face seen with >= 50
//   points in at least one scan should be in it exactly once. A map face belongs to the true face
//   nearest to its centre (same side, within 5 cm); its position error is that distance.
// Prints one JSON object per mode on stdout.
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <time.h>
#include <unistd.h>
#include <string>
#include <vector>

#include "trussseg/core/allocator.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/eval/face_metrics.hpp"
#include "trussseg/faces/face_instances.hpp"
#include "trussseg/io/face_map_file.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/io/poses_csv.hpp"
#include "trussseg/map/face_map.hpp"
#include "trussseg/seg/analytical.hpp"
#include "trussseg/sim/face_truth.hpp"
#include "trussseg/sim/scene.hpp"

namespace fs = std::filesystem;
using namespace trussseg;

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979;

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5))];
}
/// Processor time of this thread (ms): the instance step and the fusion run on it alone, and on a
/// shared core the wall clock also counts the other processes' turns.
double thread_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

struct Options {
  std::string mode, scene, mask = "improved";
  std::size_t limit = 0;
  std::vector<std::string> dirs;
  FaceInstancesConfig faces;  ///< --set KEY=VALUE changes it (choices on validation scans only)
  FaceMapConfig map;
};

/// --set KEY=VALUE: a parameter of the instance step or the map, for choosing on validation scans.
bool set_parameter(Options& o, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string k = kv.substr(0, eq);
  const float v = std::stof(kv.substr(eq + 1));
  FaceInstancesConfig& f = o.faces;
  if (k == "smooth_window") f.smoothing.window = int(v);
  else if (k == "smooth_tolerance") f.smoothing.tolerance = v;
  else if (k == "k") f.normals.k = int(v);
  else if (k == "window") f.normals.window = int(v);
  else if (k == "window_candidates") f.normals.window_candidates = int(v);
  else if (k == "max_distance") f.normals.max_distance = v;
  else if (k == "smoothness_deg") f.growing.smoothness_deg = v;
  else if (k == "curvature") f.growing.curvature_threshold = v;
  else if (k == "merge_angle_deg") f.merge_angle_deg = v;
  else if (k == "merge_distance") f.merge_distance = v;
  else if (k == "merge_residual_ratio") f.merge_residual_ratio = v;
  else if (k == "min_cluster") f.growing.min_cluster_size = int(v);
  else if (k == "footprint_share") f.fit.footprint_share = v;
  else if (k == "fit_smoothed") f.fit_smoothed = v != 0;
  else if (k == "split") f.split_junctions = v != 0;
  else if (k == "junction_ratio") f.junction_ratio = v;
  else if (k == "attach_distance") f.attach_distance = v;
  else if (k == "attach_passes") f.attach_passes = int(v);
  else if (k == "map_normal_deg") o.map.max_normal_angle_deg = v;
  else if (k == "map_plane") o.map.max_plane_distance = v;
  else if (k == "map_across") o.map.max_across_offset = v;
  else if (k == "map_overlap") o.map.min_overlap = v;
  else if (k == "map_min_points") o.map.min_points = std::uint32_t(v);
  else return false;
  return true;
}

/// One world: its scans, their poses and the true faces of its scene.
struct World {
  std::vector<ScanPose> poses;
  std::vector<TruthFace> truth;
};

World load_world(const SceneSpec& spec, const fs::path& dir, std::size_t limit) {
  World w;
  w.poses = read_poses_csv(dir / "poses.csv");
  if (limit && w.poses.size() > limit) w.poses.resize(limit);
  if (w.poses.empty()) throw InputError(dir.string() + ": no scans");
  // Test scenes are one scene per world: every scan has the same scene seed.
  w.truth = truth_faces(build_scene(spec, w.poses.front().scene_seed).mesh);
  return w;
}

/// A scan's points, true face labels and structure mask.
struct Scan {
  PointCloud cloud;
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint32_t> label;
  std::vector<std::uint8_t> mask;
  double segment_ms = 0;
};

Scan load_scan(const fs::path& file, const std::string& mask, const AnalyticalSegmenter& segmenter) {
  Scan s;
  s.cloud = read_pcd(file);
  s.points = s.cloud.positions();
  const std::vector<float> label = s.cloud.scalar("label");
  s.label.assign(label.begin(), label.end());
  if (mask == "truth") {
    s.mask.resize(s.label.size());
    for (std::size_t i = 0; i < s.label.size(); ++i) s.mask[i] = s.label[i] > 0;
  } else {
    const double t = thread_ms();
    s.mask = segmenter.segment(s.points, s.cloud.width, s.cloud.height).pred;
    s.segment_ms = thread_ms() - t;
  }
  return s;
}

nlohmann::json run_scans(const Options& o, const SceneSpec& spec, const AnalyticalSegmenter& segmenter) {
  std::size_t scans = 0, truth = 0, matched = 0, predicted = 0;
  std::vector<double> normal_deg, width_cm, width_signed_cm, instance_ms, segment_ms, recall;
  const FaceInstancesConfig& config = o.faces;
  for (const auto& dir : o.dirs) {
    const World w = load_world(spec, dir, o.limit);
    for (const auto& pose : w.poses) {
      Scan s = load_scan(fs::path(dir) / pose.file, o.mask, segmenter);
      const double t = thread_ms();
      const FaceInstances inst = segment_faces(s.points, s.mask, int(s.cloud.width), int(s.cloud.height), config);
      instance_ms.push_back(thread_ms() - t);
      segment_ms.push_back(s.segment_ms);
      const FaceScore score = match_faces(inst.face, s.label);
      const Eigen::Matrix3f to_sensor = pose.sensor_to_world.linear().transpose();
      for (const auto& m : score.truth) {
        if (m.face < 0 || m.label >= w.truth.size() || !w.truth[m.label].present) continue;
        const Face& f = inst.faces[std::size_t(m.face)];
        const TruthFace& tf = w.truth[m.label];
        const float c = std::min(1.0f, std::abs(f.normal.dot(to_sensor * tf.normal)));
        normal_deg.push_back(std::acos(c) * kDeg);
        width_cm.push_back(100.0 * std::abs(double(f.width) - double(tf.width)));
        width_signed_cm.push_back(100.0 * (double(f.width) - double(tf.width)));
      }
      ++scans;
      truth += score.truth.size();
      matched += score.matched;
      predicted += score.predicted;
      if (!score.truth.empty()) recall.push_back(double(score.matched) / double(score.truth.size()));
    }
  }
  return {{"mode", "scans"},
          {"scene", o.scene},
          {"mask", o.mask},
          {"worlds", o.dirs.size()},
          {"scans", scans},
          {"true_faces_50", truth},
          {"matched", matched},
          {"matched_pct", truth ? 100.0 * double(matched) / double(truth) : NAN},
          {"predicted_faces", predicted},
          {"median_normal_error_deg", median(normal_deg)},
          {"median_width_error_cm", median(width_cm)},
          {"p90_width_error_cm", percentile(width_cm, 0.9)},
          {"median_width_bias_cm", median(width_signed_cm)},
          {"median_instance_ms", median(instance_ms)},
          {"p95_instance_ms", percentile(instance_ms, 0.95)},
          {"median_segment_ms", median(segment_ms)}};
}

nlohmann::json run_map(const Options& o, const SceneSpec& spec, const AnalyticalSegmenter& segmenter) {
  nlohmann::json worlds = nlohmann::json::array();
  std::size_t seen_all = 0, once_all = 0, twice_all = 0, faces_all = 0, spurious_all = 0;
  std::vector<double> position_cm, build_ms, fuse_ms, size_pct;
  for (const auto& dir : o.dirs) {
    const World w = load_world(spec, dir, o.limit);
    FaceMap map(o.map);
    std::vector<std::uint32_t> best_count(w.truth.size(), 0);
    double instance = 0, fuse = 0, segment = 0;
    std::uint64_t point_bytes = 0;
    const FaceInstancesConfig& config = o.faces;
    for (const auto& pose : w.poses) {
      Scan s = load_scan(fs::path(dir) / pose.file, o.mask, segmenter);
      segment += s.segment_ms;
      for (const auto& p : s.points) point_bytes += is_valid(p) ? 3 * sizeof(float) : 0;
      std::map<std::uint32_t, std::uint32_t> count;
      for (const auto l : s.label)
        if (l > 0) ++count[l];
      for (const auto& [l, n] : count)
        if (l < best_count.size()) best_count[l] = std::max(best_count[l], n);
      double t = thread_ms();
      const FaceInstances inst = segment_faces(s.points, s.mask, int(s.cloud.width), int(s.cloud.height), config);
      instance += thread_ms() - t;
      t = thread_ms();
      map.add_scan(inst.faces, pose.sensor_to_world);
      fuse += thread_ms() - t;
    }
    // Each map face to the true face nearest its centre, on the same side, within 5 cm.
    std::vector<std::uint32_t> copies(w.truth.size(), 0);
    std::size_t spurious = 0;
    for (const MapFace& m : map.faces()) {
      float best = 0.05f;
      std::size_t at = 0;
      for (std::size_t l = 1; l < w.truth.size(); ++l) {
        const TruthFace& tf = w.truth[l];
        if (!tf.present || tf.normal.dot(m.normal) < std::cos(20.0 / kDeg)) continue;
        const float d = distance_to_face(tf, m.centre);
        if (d < best) best = d, at = l;
      }
      if (at == 0) {
        ++spurious;
        continue;
      }
      ++copies[at];
      position_cm.push_back(100.0 * best);
      if (std::getenv("MAPDEBUG") && at < 400) {
        const TruthFace& tf = w.truth[at];
        const Eigen::Vector3f d = m.centre - tf.centre;
        std::fprintf(stderr, "truth %zu L %.2f | along %.3f across %.3f plane %.3f ang %.1f w %.3f l %.2f views %u pts %lu\n", at,
                     tf.length, tf.axis.dot(d), tf.normal.cross(tf.axis).dot(d), tf.normal.dot(d),
                     std::acos(std::min(1.0f, tf.normal.dot(m.normal))) * kDeg, m.width, m.length, m.views,
                     (unsigned long)m.points);
      }
    }
    std::size_t seen = 0, once = 0, twice = 0;
    for (std::size_t l = 1; l < w.truth.size(); ++l) {
      if (best_count[l] < 50) continue;
      ++seen;
      once += copies[l] == 1;
      twice += copies[l] > 1;
    }
    const fs::path tmp = fs::temp_directory_path() / ("bench_faces_map_" + std::to_string(::getpid()) + ".json");
    write_face_map_json(map, tmp);
    const double bytes = double(fs::file_size(tmp));
    fs::remove(tmp);
    worlds.push_back({{"dir", dir}, {"scans", w.poses.size()}, {"map_faces", map.faces().size()}, {"seen_faces", seen},
                      {"present_once", once}, {"duplicated", twice}, {"spurious", spurious},
                      {"instance_ms", instance}, {"fuse_ms", fuse}, {"segment_ms", segment},
                      {"map_json_bytes", bytes}, {"map_memory_bytes", map.memory_bytes()}, {"point_bytes", point_bytes}});
    seen_all += seen, once_all += once, twice_all += twice, faces_all += map.faces().size(), spurious_all += spurious;
    build_ms.push_back(instance + fuse);
    fuse_ms.push_back(fuse);
    size_pct.push_back(100.0 * bytes / double(std::max<std::uint64_t>(point_bytes, 1)));
  }
  return {{"mode", "map"},
          {"scene", o.scene},
          {"mask", o.mask},
          {"worlds", worlds},
          {"seen_faces", seen_all},
          {"present_once_pct", seen_all ? 100.0 * double(once_all) / double(seen_all) : NAN},
          {"duplicated_pct", seen_all ? 100.0 * double(twice_all) / double(seen_all) : NAN},
          {"map_faces", faces_all},
          {"spurious", spurious_all},
          {"median_position_error_cm", median(position_cm)},
          {"median_build_ms", median(build_ms)},
          {"median_fuse_ms", median(fuse_ms)},
          {"median_size_pct", median(size_pct)}};
}

int usage() {
  std::fprintf(stderr, "usage: bench_faces scans|map --scene S [--mask truth|improved] [--limit N] [--set KEY=VALUE]... DIR...\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  retain_freed_memory();
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  Options o;
  if (argc < 2) return usage();
  o.mode = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--scene" || a == "--mask" || a == "--limit" || a == "--set") && i + 1 >= argc) return usage();
    if (a == "--set") {
      if (!set_parameter(o, argv[++i])) return usage();
      continue;
    }
    if (a == "--scene") o.scene = argv[++i];
    else if (a == "--mask") o.mask = argv[++i];
    else if (a == "--limit") o.limit = std::stoul(argv[++i]);
    else if (a.starts_with("--")) return usage();
    else o.dirs.push_back(a);
  }
  if ((o.mode != "scans" && o.mode != "map") || o.scene.empty() || o.dirs.empty() ||
      (o.mask != "truth" && o.mask != "improved"))
    return usage();
  try {
    const SceneSpec spec = load_scene_spec(o.scene);
    const AnalyticalSegmenter segmenter(analytical_config_for_mode("improved"));
    const nlohmann::json r = o.mode == "scans" ? run_scans(o, spec, segmenter) : run_map(o, spec, segmenter);
    std::printf("%s\n", r.dump().c_str());
  } catch (const InputError& e) {
    std::fprintf(stderr, "bench_faces: %s\n", e.what());
    return 2;
  }
  return 0;
}
