#pragma once
// The arithmetic precision of the networks' matrix products.
//
// bf16 runs the products with bfloat16 inputs and fp32 accumulation (oneDNN's AVX512_BF16 kernels
// in Debian's libtorch, 2-4x the fp32 rate on CPUs that have them) while weights, BatchNorm and
// LayerNorm statistics, the loss and every scatter-add stay fp32. It is libtorch's CPU autocast
// switched on for a scope: autocast turns the linear layers and dense products to bf16 by itself,
// and the sparse convolutions (sparse/conv.hpp) read the same switch for their gathered products.
#include <string>

namespace trussseg::learn {

enum class Precision { fp32, bf16 };

/// "fp32" or "bf16"; throws InputError naming --precision otherwise.
Precision parse_precision(const std::string& text);
std::string to_string(Precision p);

/// Whether the products of this thread run in bf16 now (a PrecisionScope of bf16 is open).
bool bf16_products();

/// Sets the precision for its lifetime on this thread, restoring the previous one after.
class PrecisionScope {
 public:
  explicit PrecisionScope(Precision p);
  ~PrecisionScope();
  PrecisionScope(const PrecisionScope&) = delete;
  PrecisionScope& operator=(const PrecisionScope&) = delete;

 private:
  bool was_enabled_;
  int dtype_;  ///< the previous autocast dtype (an at::ScalarType)
};

}  // namespace trussseg::learn
