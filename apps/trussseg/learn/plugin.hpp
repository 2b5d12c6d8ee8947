#pragma once
// Inside the learned-methods plugin: the functions its table (learn_plugin.hpp) points to; the
// inference is the learning library's (trussseg/learn/learned_segmenter.hpp).
#include "learn_plugin.hpp"

namespace trussseg::cli {

/// Trains and writes the model directory; throws InputError on bad options or data.
void run_train(const TrainRequest& request);  // train.cpp

}  // namespace trussseg::cli
