#pragma once
// Scan poses as the simulator writes them (poses.csv, include/trussseg/sim/dataset.hpp):
//   index,file,tx,ty,tz,qw,qx,qy,qz[,scene_seed]   p_world = q * p_sensor + t
// For real data, any file of these columns: one row per scan, the scan's file name in `file`
// (relative to the scans' directory), the quaternion normalized on reading.
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace trussseg {

struct ScanPose {
  std::size_t index = 0;
  std::string file;
  Eigen::Isometry3f sensor_to_world = Eigen::Isometry3f::Identity();
  std::uint64_t scene_seed = 0;  ///< 0 when the column is absent
};

/// Throws InputError naming the file and line: a header other than the above, a missing or
/// non-numeric value, a zero quaternion, a repeated file.
std::vector<ScanPose> read_poses_csv(const std::filesystem::path& path);

}  // namespace trussseg
