#pragma once
// The one thing trussseg reads from an Ouster sensor's metadata JSON (the driver's
// `get_metadata` / `--meta` file): the rows' column shifts of a staggered scan (core/stagger.hpp).
#include <filesystem>
#include <vector>

namespace trussseg {

/// `pixel_shift_by_row` of an Ouster metadata file: under `lidar_data_format` (firmware 2.4 and
/// later), `data_format` (the legacy layout) or at the top level. InputError "PATH: ..." for a file
/// that is not JSON or has no such list of integers.
std::vector<int> read_pixel_shift_by_row(const std::filesystem::path& path);

}  // namespace trussseg
