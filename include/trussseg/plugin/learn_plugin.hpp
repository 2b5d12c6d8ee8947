#pragma once
// The learned methods live in a plugin, libtrussseg_learn_plugin.so (apps/trussseg/learn), loaded on
// first use, so that front ends which never run a learned method do not load libtorch (about 150 MB
// resident). This header is the whole interface between a front end (the CLI, the Python module) and
// the plugin; all are built by the same build with the same compiler, so C++ types cross it. Change
// anything here (or in a type it names) and bump kLearnPluginVersion.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "trussseg/learn/train_settings.hpp"
#include "trussseg/plugin/learned_method.hpp"

namespace trussseg::plugin {

/// `trussseg train`'s options, filled by the executable's CLI11 definitions (cmd_train.cpp).
struct TrainRequest {
  std::string model = "pointnet2";
  std::string features = "VC";
  std::vector<std::string> data;  ///< --data: directories of labelled scans, their scans in order
  std::string out, label_field = "label";
  std::string init;  ///< model directory to fine-tune from; empty: random initial weights
  double val_split = 0.2;
  int threads = 0;
  float radius_scale = 1.0f;
  int normals_k = 10;
  std::size_t max_scans = 0;
  bool no_rotate = false;
  bool points_given = false;  ///< --points was on the command line (else --init keeps the base's count)
  float block = 0;            ///< --block: side of the square input blocks (m); 0 = whole scans
  bool block_given = false;   ///< --block was on the command line (else --init keeps the base's)
  float voxel = 0.05f;        ///< --voxel: minkunet34c's voxel side, ptv3's grid cell (m)
  bool lr_given = false;      ///< --lr was on the command line (else each model's own default)
  bool small = false;         ///< --small: ptv3's CPU-sized configuration instead of the paper's
  int bench_steps = 0;        ///< --bench-steps: time this many optimiser steps, write no model (0 = train)
  std::string snapshot;       ///< --snapshot: with --resume, write the run's best weights so far there, train nothing
  std::string weights = "fp32";  ///< --weights: fp32 | bf16 storage of the written model.pt
  /// The first of the options that shape the network or its input (--points, --block, --voxel,
  /// --small, --radius-scale, --normals-k) given on the command line, empty if none: a resumed run
  /// refuses them, since it keeps the interrupted run's own (run.json in --out).
  std::string shape_option_given;
  learn::TrainSettings opt;
};

inline constexpr int kLearnPluginVersion = 10;

/// What the plugin's entry point returns. Both functions throw InputError on bad input.
struct LearnPlugin {
  int version;  ///< kLearnPluginVersion of the plugin's build
  CloudSegmenter (*make_learned_segmenter)(const LearnedOptions& options);
  void (*run_train)(const TrainRequest& request);
};

/// The plugin's one exported symbol.
inline constexpr const char* kLearnPluginEntry = "trussseg_learn_plugin";

/// The loader (src/plugin/learn_plugin.cpp, library trussseg_plugin_loader): opens the file named by
/// $TRUSSSEG_LEARN_PLUGIN, else `default_file` (each front end knows where the build put the plugin
/// relative to itself), once per process; later calls return the same table whatever they pass.
/// Throws InputError "`what`: ..." when there is no plugin or it does not load.
const LearnPlugin& load_learn_plugin(const std::string& what, const std::filesystem::path& default_file);

}  // namespace trussseg::plugin

extern "C" const trussseg::plugin::LearnPlugin* trussseg_learn_plugin();
