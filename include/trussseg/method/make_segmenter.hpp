#pragma once
// One segmenter from one MethodSpec, for every front end: the analytical config resolved once
// (mode, then config), the learned model loaded through the plugin, no returns decided by the
// spec's rule for either method.
#include "trussseg/method/method_spec.hpp"
#include "trussseg/seg/analytical_config.hpp"

namespace trussseg::method {

using plugin::CloudDecision;
using plugin::CloudSegmenter;

/// The analytical config the spec names: the mode's preset, or the config (file or text) with the
/// mode's preset as its base where both are given. InputError naming the field (`names`).
AnalyticalConfig analytical_config(const MethodSpec& spec, const FieldNames& names = {});

/// Builds the segmenter once (reading configs, loading models). Throws InputError "FIELD: ..." with
/// the spec's fields spelled by `names`: a setting of the other method, a missing model, a list of
/// thresholds (more_thresholds carries evaluate's further ones), a bad value.
CloudSegmenter make_segmenter(const MethodSpec& spec, const FieldNames& names = {});

/// `message` with a leading spec field ("votes: ...", "--votes: ...") spelled by `names`: for
/// errors raised below make_segmenter (the plugin, the config parser).
std::string spelled(const std::string& message, const FieldNames& names);

}  // namespace trussseg::method
