// The loader of the learned-methods plugin (see include/trussseg/plugin/learn_plugin.hpp). A build
// without libtorch has no plugin: its front ends pass an empty default file, and the learned methods
// say so.
#include "trussseg/plugin/learn_plugin.hpp"

#include <dlfcn.h>
#include <malloc.h>

#include <cstdlib>

#include "trussseg/core/error.hpp"

namespace trussseg::plugin {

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

Loaded load(const std::filesystem::path& default_file) {
  std::string file;
  if (const char* env = std::getenv("TRUSSSEG_LEARN_PLUGIN"); env && *env) {
    file = env;
  } else if (!default_file.empty()) {
    file = default_file.string();
  } else {
    return {nullptr, "this build of trussseg has no libtorch (TRUSSSEG_WITH_TORCH)"};
  }
  const std::string where = "learned-methods plugin " + file + ": ";
  // Never closed: the segmenters it makes run its code until the process ends. Lazy binding: with
  // RTLD_NOW the loader resolves every symbol of libtorch up front, a quarter of a second of
  // start-up for the few hundred functions a run calls (the plugin links with --no-undefined, so
  // a symbol that is missing still fails at link time, not in the middle of a run).
  void* handle = ::dlopen(file.c_str(), RTLD_LAZY | RTLD_LOCAL);
  // The networks allocate and free tensors of tens of MB for every scan. Past glibc's largest
  // dynamic mmap threshold (32 MB) each is mapped and unmapped again, and its pages fault in anew
  // scan after scan; kept in the heap (and the heap not trimmed) they are reused. The peak does
  // not grow: what stays resident is what the previous scan already touched.
  ::mallopt(M_MMAP_THRESHOLD, 256 << 20);
  ::mallopt(M_TRIM_THRESHOLD, 512 << 20);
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

const LearnPlugin& load_learn_plugin(const std::string& what, const std::filesystem::path& default_file) {
  static const Loaded loaded = load(default_file);
  if (!loaded.table) throw InputError(what + ": " + loaded.error);
  return *loaded.table;
}

}  // namespace trussseg::plugin
