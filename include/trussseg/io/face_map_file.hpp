#pragma once
// The face map as a JSON file, written atomically and read back:
//   {"format": "trussseg-face-map", "version": 1, "scans": N,
//    "faces": [{"centre": [x,y,z], "normal": [..], "axis": [..], "width": w, "length": l,
//               "residual": r, "views": v, "points": p, "bar": b, "shape": "planar"|"curved"}, ...]}
// Lengths in metres, the world frame of the poses the map was built with; `bar` numbers the bars
// 0.. in order of their first face (-1: none).
#include <filesystem>
#include <vector>

#include "trussseg/map/face_map.hpp"

namespace trussseg {

struct FaceMapFile {
  std::vector<MapFace> faces;
  std::size_t scans = 0;
};

void write_face_map_json(const FaceMap& map, const std::filesystem::path& path);
/// Throws InputError naming the file and the problem (not JSON, wrong format, a missing or
/// non-finite value, a normal or axis that is not a unit vector).
FaceMapFile read_face_map_json(const std::filesystem::path& path);

}  // namespace trussseg
