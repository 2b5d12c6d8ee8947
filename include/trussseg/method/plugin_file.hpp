#pragma once
// Where a front end that is an executable (the CLI, the ROS node) finds the learned-methods plugin.
#include <filesystem>
#include <string>

namespace trussseg::method {

/// The plugin the build put next to the running executable; empty where $TRUSSSEG_LEARN_PLUGIN
/// names one (the loader reads it) or the build has no libtorch. InputError "`what`: ..." when the
/// executable cannot be found.
std::filesystem::path learn_plugin_next_to_executable(const std::string& what);

}  // namespace trussseg::method
