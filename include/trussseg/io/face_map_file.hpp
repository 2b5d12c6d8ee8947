#pragma once
// The face map as a JSON file, written atomically and read back. Version 2 (written) holds one row
// of numbers per face under named columns, so a map of thousands of faces does not repeat its keys
// thousands of times:
//   {"format": "trussseg-face-map", "version": 2, "scans": N,
//    "columns": ["cx", "cy", "cz", "nx", "ny", "nz", "ax", "ay", "az", "width", "length", "residual",
//                "views", "points", "bar", "curved"],
//    "faces": [[2.0093, -1.9979, 10.1478, 0.002, 0.0051, 1, ...], ...]}
// (c: the centre, n: the unit normal, a: the unit axis along the face, curved: 1 for a curved
// surface, 0 for a planar face). Version 1 (read) has an object per face: {"centre": [x,y,z],
// "normal", "axis", "width", "length", "residual", "views", "points", "bar", "shape":
// "planar"|"curved"}. Lengths in metres, the world frame of the poses the map was built with;
// `bar` numbers the bars 0.. in order of their first face (-1: none).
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
