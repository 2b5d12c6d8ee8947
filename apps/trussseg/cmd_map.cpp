// trussseg map: one map of bar faces from many posed scans (face_map.hpp), as JSON and a mesh.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "methods.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/faces/face_instances.hpp"
#include "trussseg/io/cloud_checks.hpp"
#include "trussseg/io/face_map_file.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/io/poses_csv.hpp"
#include "trussseg/map/face_map.hpp"
#include "trussseg/sim/face_truth.hpp"
#include "trussseg/sim/mesh_io.hpp"

namespace trussseg::cli {

// cmd_faces.cpp
std::vector<std::uint8_t> structure_mask(const PointCloud& cloud, const std::string& mask_field,
                                         const CloudSegmenter& segment, const std::string& name);

namespace {

namespace fs = std::filesystem;

struct MapOptions {
  MethodOptions method;
  std::string dir, poses, mask_field;
  std::vector<std::string> outs;
  std::size_t limit = 0;
};

void run(const MapOptions& o) {
  std::string json, mesh;
  route_outputs(o.outs, {{".json", &json}, {".ply", &mesh}, {".obj", &mesh}});
  if (json.empty()) throw InputError("-o: the map needs a .json output (and may have a .ply or .obj mesh)");
  const fs::path poses_file = o.poses.empty() ? fs::path(o.dir) / "poses.csv" : fs::path(o.poses);
  std::vector<ScanPose> poses = read_poses_csv(poses_file);
  if (o.limit && poses.size() > o.limit) poses.resize(o.limit);
  if (poses.empty()) throw InputError(poses_file.string() + ": no scans");
  // One spec for the segmenter and the faces: the metadata file, if any, is read once.
  const method::MethodSpec spec = method_spec(o.method);
  const CloudSegmenter segment = method::make_segmenter(spec, kOptionNames);
  FaceInstancesConfig config;
  config.pixel_shift_by_row = spec.pixel_shift_by_row;
  const auto start = std::chrono::steady_clock::now();
  FaceMap map;
  for (const auto& pose : poses) {
    const fs::path file = fs::path(o.dir) / pose.file;
    const PointCloud cloud = read_pcd(file);
    require_valid_points(cloud, file.string());
    const auto mask = structure_mask(cloud, o.mask_field, segment, file.string());
    const FaceInstances inst = segment_faces(cloud.positions(), mask, int(cloud.width), int(cloud.height), config);
    map.add_scan(inst.faces, pose.sensor_to_world);
  }
  write_face_map_json(map, json);
  if (!mesh.empty()) write_mesh(face_map_mesh(map.faces()), mesh);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("map: %zu scans -> %s: %zu faces, %zu bars, %.2f s\n", poses.size(), json.c_str(), map.faces().size(),
              map.bars().size(), s);
}

}  // namespace

void add_map_command(CLI::App& app) {
  auto o = std::make_shared<MapOptions>();
  auto* cmd = app.add_subcommand("map", "Fuse the bar faces of many posed scans into one map (JSON, and a PLY/OBJ mesh)");
  add_method_options(*cmd, o->method);
  cmd->add_option("DIR", o->dir, "directory of the scans (PCD)")->required();
  cmd->add_option("--poses", o->poses,
                  "poses file: index,file,tx,ty,tz,qw,qx,qy,qz[,scene_seed], sensor to world (default: DIR/poses.csv, "
                  "as simulate writes it)");
  cmd->add_option("-o,--out", o->outs, "MAP.json (the map, read back by the library) and optionally MAP.ply or MAP.obj")
      ->required();
  cmd->add_option("--mask-field", o->mask_field,
                  "field whose values > 0 mark structure (default: pred if a cloud has it, else the method's "
                  "segmentation; label = the simulator's truth)");
  cmd->add_option("--limit", o->limit, "the first N scans of the poses file only (0 = all)");
  cmd->callback([o] { run(*o); });
}

}  // namespace trussseg::cli
