#include "data_dirs.hpp"

#include "trussseg/core/error.hpp"
#include "trussseg/io/pcd_directory.hpp"

namespace trussseg::cli {

std::vector<std::vector<std::filesystem::path>> list_data_dirs(const std::vector<std::string>& dirs) {
  std::vector<std::vector<std::filesystem::path>> files;
  std::vector<std::filesystem::path> seen;
  for (std::size_t s = 0; s < dirs.size(); ++s) {
    files.push_back(list_pcd_files(dirs[s]));
    std::error_code ec;
    std::filesystem::path key = std::filesystem::weakly_canonical(dirs[s], ec);
    if (ec) key = dirs[s];
    for (std::size_t t = 0; t < seen.size(); ++t)
      if (seen[t] == key) throw InputError("--data " + dirs[s] + ": given twice (also as " + dirs[t] + ")");
    seen.push_back(std::move(key));
  }
  return files;
}

}  // namespace trussseg::cli
