#pragma once
// The `--data DIR...` of `evaluate`, `tune` and `train`: several directories (the worlds of a split) scored
// as one set.
#include <filesystem>
#include <string>
#include <vector>

namespace trussseg::cli {

/// Each directory's PCD files in name order, one list per directory. A directory given twice (in
/// any spelling) would count its clouds twice, so it is an InputError naming both spellings.
std::vector<std::vector<std::filesystem::path>> list_data_dirs(const std::vector<std::string>& dirs);

}  // namespace trussseg::cli
