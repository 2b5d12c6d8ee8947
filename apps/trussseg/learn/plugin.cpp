// The learned-methods plugin's entry point: the table the executable's loader (learn_plugin.cpp) asks for.
#include "learn/plugin.hpp"
#include "trussseg/learn/cpu_allocator.hpp"
#include "trussseg/learn/learned_segmenter.hpp"

extern "C" __attribute__((visibility("default"))) const trussseg::cli::LearnPlugin* trussseg_learn_plugin() {
  // Training and inference both: the plugin's tensors come from the caching allocator from here on.
  trussseg::learn::install_cpu_cache();
  static const trussseg::cli::LearnPlugin table{trussseg::cli::kLearnPluginVersion,
                                                &trussseg::learn::make_learned_segmenter, &trussseg::cli::run_train};
  return &table;
}
