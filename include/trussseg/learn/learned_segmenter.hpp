#pragma once
// The learned methods' inference: a model directory loaded once, then a segmenter of clouds. The
// learned-methods plugin's table points to it; front ends reach it through method::make_segmenter.
#include "trussseg/plugin/learned_method.hpp"

namespace trussseg::learn {

/// Loads the model once and returns a segmenter; throws InputError on a bad model dir/option.
plugin::CloudSegmenter make_learned_segmenter(const plugin::LearnedOptions& options);

}  // namespace trussseg::learn
