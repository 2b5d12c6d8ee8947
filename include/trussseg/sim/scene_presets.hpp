#pragma once
// Scene presets compiled into the library (the YAML text of configs/scenes/NAME.yaml).
#include <string>
#include <string_view>
#include <vector>

namespace trussseg {

struct ScenePreset {
  std::string_view name;  ///< the file name without .yaml: "ortho-test", "train", ...
  std::string_view yaml;  ///< the file's text, comments included
};

const std::vector<ScenePreset>& builtin_scene_presets();

/// The presets' names, in builtin_scene_presets() order.
std::vector<std::string> scene_preset_names();

}  // namespace trussseg
