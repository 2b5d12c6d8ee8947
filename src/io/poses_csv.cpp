#include "trussseg/io/poses_csv.hpp"

#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

#include "trussseg/core/error.hpp"
#include "trussseg/core/printable.hpp"
#include "trussseg/io/read_file.hpp"

namespace trussseg {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

float number(const std::string& s, const std::string& where) {
  float v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
    throw InputError(where + ": '" + printable(s) + "' is not a finite number");
  return v;
}

}  // namespace

std::vector<ScanPose> read_poses_csv(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::istringstream in(read_text_file(path, "poses file"));
  std::string line;
  if (!std::getline(in, line)) throw InputError(name + ": empty, expected a header index,file,tx,ty,tz,qw,qx,qy,qz");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const bool seeded = line == "index,file,tx,ty,tz,qw,qx,qy,qz,scene_seed";
  if (!seeded && line != "index,file,tx,ty,tz,qw,qx,qy,qz")
    throw InputError(name + ":1: header must be index,file,tx,ty,tz,qw,qx,qy,qz[,scene_seed]");
  std::vector<ScanPose> poses;
  std::set<std::string> files;
  for (std::size_t row = 2; std::getline(in, line); ++row) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::string where = name + ":" + std::to_string(row);
    const auto c = split(line);
    if (c.size() != (seeded ? 10u : 9u)) throw InputError(where + ": expected " + (seeded ? "10" : "9") + " columns");
    ScanPose p;
    const auto [e, ec] = std::from_chars(c[0].data(), c[0].data() + c[0].size(), p.index);
    if (ec != std::errc() || e != c[0].data() + c[0].size()) throw InputError(where + ": index is not an integer");
    p.file = c[1];
    if (p.file.empty() || !files.insert(p.file).second) throw InputError(where + ": empty or repeated file '" + printable(p.file) + "'");
    float v[7];
    for (int k = 0; k < 7; ++k) v[k] = number(c[std::size_t(2 + k)], where);
    Eigen::Quaternionf q(v[3], v[4], v[5], v[6]);
    if (!(q.norm() > 1e-6f)) throw InputError(where + ": the quaternion is zero");
    p.sensor_to_world = Eigen::Isometry3f::Identity();
    p.sensor_to_world.linear() = q.normalized().toRotationMatrix();
    p.sensor_to_world.translation() = Eigen::Vector3f(v[0], v[1], v[2]);
    if (seeded) {
      const auto [e2, ec2] = std::from_chars(c[9].data(), c[9].data() + c[9].size(), p.scene_seed);
      if (ec2 != std::errc() || e2 != c[9].data() + c[9].size()) throw InputError(where + ": scene_seed is not an integer");
    }
    poses.push_back(std::move(p));
  }
  return poses;
}

}  // namespace trussseg
