#pragma once
// PCD v0.7 files (the Point Cloud Library's format): ascii, binary and binary_compressed (LZF).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "trussseg/core/point_cloud.hpp"

namespace trussseg {

enum class PcdEncoding { Ascii, Binary, BinaryCompressed };

/// "ascii" | "binary" | "binary_compressed"; throws InputError on anything else.
PcdEncoding parse_pcd_encoding(const std::string& name);
const char* to_string(PcdEncoding e);

/// What the header said beyond the cloud itself (for `trussseg info`).
struct PcdFileInfo {
  std::string version;  ///< the VERSION value as written ("0.7"), empty if the line was absent
  PcdEncoding encoding = PcdEncoding::Binary;
  std::size_t header_bytes = 0;  ///< offset of the first data byte
};

/// Reads a PCD file. Every malformed or lying file raises InputError whose message names the file.
/// `info`, if given, receives the header facts that PointCloud does not keep.
PointCloud read_pcd(const std::filesystem::path& path, PcdFileInfo* info = nullptr);
/// Parses PCD bytes held in memory (the fuzz target's entry point); `name` is used in messages.
PointCloud parse_pcd(const std::uint8_t* data, std::size_t size, const std::string& name = "<memory>",
                     PcdFileInfo* info = nullptr);

/// Writes atomically (temporary file + rename): a failure never leaves a partial file at `path`.
/// ascii writes the shortest text that reads back to the identical float (so round trips are exact).
void write_pcd(const PointCloud& cloud, const std::filesystem::path& path,
               PcdEncoding encoding = PcdEncoding::Binary);

/// The bytes write_pcd() writes, in memory (for a writer that also hashes them, as the simulator's
/// manifest does, without reading the file back). `name` is used in messages.
std::vector<std::uint8_t> encode_pcd(const PointCloud& cloud, PcdEncoding encoding = PcdEncoding::Binary,
                                     const std::string& name = "<memory>");

}  // namespace trussseg
