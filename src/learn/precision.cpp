#include "trussseg/learn/precision.hpp"

#include <ATen/autocast_mode.h>

#include "trussseg/core/error.hpp"

namespace trussseg::learn {

Precision parse_precision(const std::string& text) {
  if (text == "fp32") return Precision::fp32;
  if (text == "bf16") return Precision::bf16;
  throw InputError("--precision: '" + text + "' is not fp32 or bf16");
}

std::string to_string(Precision p) { return p == Precision::bf16 ? "bf16" : "fp32"; }

bool bf16_products() { return at::autocast::is_cpu_enabled() && at::autocast::get_autocast_cpu_dtype() == at::kBFloat16; }

PrecisionScope::PrecisionScope(Precision p)
    : was_enabled_(at::autocast::is_cpu_enabled()), dtype_(int(at::autocast::get_autocast_cpu_dtype())) {
  at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  at::autocast::set_cpu_enabled(p == Precision::bf16);
}

PrecisionScope::~PrecisionScope() {
  at::autocast::set_cpu_enabled(was_enabled_);
  at::autocast::set_autocast_cpu_dtype(at::ScalarType(dtype_));
  // Autocast caches the bf16 copies of the weights it cast while enabled: they are stale once the
  // optimiser steps.
  at::autocast::clear_cache();
}

}  // namespace trussseg::learn
