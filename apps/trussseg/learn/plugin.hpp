#pragma once
// Inside the learned-methods plugin: the functions its table (learn_plugin.hpp) points to.
#include "learn_plugin.hpp"

namespace trussseg::cli {

/// Loads the model once and returns a segmenter; throws InputError on a bad model dir/option.
CloudSegmenter make_learned_segmenter(const LearnedOptions& options);  // learned_segmenter.cpp
/// Trains and writes the model directory; throws InputError on bad options or data.
void run_train(const TrainRequest& request);  // train.cpp

}  // namespace trussseg::cli
