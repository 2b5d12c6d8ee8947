// The loader of the learned-methods plugin (see learn_plugin.hpp). Without libtorch the build has no
// plugin, and the learned commands say so.
#include "learn_plugin.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "trussseg/core/error.hpp"

namespace trussseg::cli {

namespace {

struct Loaded {
  const LearnPlugin* table = nullptr;
  std::string error;  ///< why there is no table: the rest of the line after "what: "
};

/// dlerror() usually starts with the file's name; drop it, the message names the file already.
std::string dl_error(const std::string& file) {
  const char* e = ::dlerror();
  std::string s = e ? e : "unknown error";
  if (s.starts_with(file + ": ")) s.erase(0, file.size() + 2);
  return s;
}

Loaded load() {
  std::string file;
  if (const char* env = std::getenv("TRUSSSEG_LEARN_PLUGIN"); env && *env) {
    file = env;
  } else {
#ifdef TRUSSSEG_LEARN_PLUGIN_FILE
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) return {nullptr, "cannot find the learned-methods plugin: /proc/self/exe: " + ec.message()};
    file = (exe.parent_path() / TRUSSSEG_LEARN_PLUGIN_FILE).string();
#else
    return {nullptr, "this build of trussseg has no libtorch (TRUSSSEG_WITH_TORCH)"};
#endif
  }
  const std::string where = "learned-methods plugin " + file + ": ";
  // Never closed: the segmenters it makes run its code until the process ends.
  void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) return {nullptr, where + dl_error(file)};
  auto entry = reinterpret_cast<decltype(&trussseg_learn_plugin)>(::dlsym(handle, kLearnPluginEntry));
  if (!entry) return {nullptr, where + dl_error(file)};
  const LearnPlugin* table = entry();
  if (!table || table->version != kLearnPluginVersion)
    return {nullptr, where + "interface version " + (table ? std::to_string(table->version) : "none") +
                         ", this trussseg needs " + std::to_string(kLearnPluginVersion)};
  return {table, {}};
}

}  // namespace

const LearnPlugin& learn_plugin(const std::string& what) {
  static const Loaded loaded = load();
  if (!loaded.table) throw InputError(what + ": " + loaded.error);
  return *loaded.table;
}

}  // namespace trussseg::cli
