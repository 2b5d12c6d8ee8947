#include "trussseg/method/plugin_file.hpp"

#include <cstdlib>
#include <system_error>

#include "trussseg/core/error.hpp"

namespace trussseg::method {

std::filesystem::path learn_plugin_next_to_executable(const std::string& what) {
#ifdef TRUSSSEG_LEARN_PLUGIN_FILE
  const char* env = std::getenv("TRUSSSEG_LEARN_PLUGIN");
  if (env && *env) return {};
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw InputError(what + ": cannot find the learned-methods plugin: /proc/self/exe: " + ec.message());
  return exe.parent_path() / TRUSSSEG_LEARN_PLUGIN_FILE;
#else
  (void)what;
  return {};
#endif
}

}  // namespace trussseg::method
