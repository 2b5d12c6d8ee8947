// Where the CLI finds its learned-methods plugin: next to the executable (the build puts it there).
#include "learn_plugin.hpp"

#include "trussseg/method/plugin_file.hpp"

namespace trussseg::cli {

const LearnPlugin& learn_plugin(const std::string& what) {
  return plugin::load_learn_plugin(what, method::learn_plugin_next_to_executable(what));
}

}  // namespace trussseg::cli
