#pragma once
// Sparse convolution (gather -> GEMM -> scatter-add per kernel offset) and the layers built on it.
// Weights are (k^3, C_in, C_out): row u of the kernel map's offsets (sparse_tensor.hpp) multiplies
// the inputs it pairs. The forward and backward passes run on whatever device the features are on;
// on the CPU the scatter is a conflict-free parallel loop (an offset pairs each output row at most
// once), elsewhere libtorch's index_add_.
#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/pimpl.h>

#include "trussseg/learn/sparse/sparse_tensor.hpp"

namespace trussseg::learn::sparse {

/// How the gradients of a convolution are formed. `custom` (the default, a
/// torch::autograd::Function) recomputes the gathers in the backward pass and keeps only the input
/// features; `autograd` composes index_select / mm / index_add_ and lets autograd keep every
/// gathered block. bench/bench_sparse_conv measures both (docs/learning.md).
enum class ConvBackward { custom, autograd };

/// features (in_rows, C_in) through `map` with weight (k^3, C_in, C_out) -> (out_rows, C_out).
/// `transposed` reads the map from its output side to its input side (a transposed convolution
/// onto the finer sites of a strided map): then features have out_rows rows and the result in_rows.
torch::Tensor convolve(const torch::Tensor& features, const torch::Tensor& weight, const KernelMap& map,
                       bool transposed = false, ConvBackward backward = ConvBackward::custom);

struct SparseConvOptions {
  SparseConvOptions(int in, int out, int kernel) : in_channels(in), out_channels(out), kernel_size(kernel) {}
  int in_channels, out_channels, kernel_size;
  int stride = 1;        ///< 1: submanifold (output sites = input sites); s: sites at s x the input stride
  int dilation = 1;
  bool transposed = false;  ///< onto the sites at input stride / stride, which must exist
  bool bias = false;        ///< MinkowskiEngine's default is none: a BatchNorm follows
  ConvBackward backward = ConvBackward::custom;
  SparseConvOptions& with_stride(int s) { stride = s; return *this; }
  SparseConvOptions& with_dilation(int d) { dilation = d; return *this; }
  SparseConvOptions& as_transposed() { transposed = true; return *this; }
  SparseConvOptions& with_bias(bool b = true) { bias = b; return *this; }
};

/// Weights start Kaiming-normal with fan-out k^3 C_out (as MinkowskiEngine's networks initialise
/// them), the bias at zero.
class SparseConvImpl : public torch::nn::Module {
 public:
  explicit SparseConvImpl(const SparseConvOptions& options);
  SparseTensor forward(const SparseTensor& x);
  const SparseConvOptions& options() const { return options_; }
  torch::Tensor weight, bias;

 private:
  SparseConvOptions options_;
};
TORCH_MODULE(SparseConv);

/// While one lives, convolutions constructed on this thread hold uninitialised bf16 weights: for a
/// network whose weights are loaded next and whose products run in bf16 (inference). The products
/// read them as they are, so the weights take half the memory, the fp32 ones are never made, and
/// no scan pays for casting them. A network that trains keeps fp32 master weights.
class Bf16WeightsScope {
 public:
  explicit Bf16WeightsScope(bool active = true);
  ~Bf16WeightsScope();
  Bf16WeightsScope(const Bf16WeightsScope&) = delete;
  Bf16WeightsScope& operator=(const Bf16WeightsScope&) = delete;

 private:
  bool was_active_;
};

/// BatchNorm1d over the rows (active sites) of a sparse tensor: momentum 0.1, eps 1e-5.
class SparseBatchNormImpl : public torch::nn::Module {
 public:
  explicit SparseBatchNormImpl(int channels);
  SparseTensor forward(const SparseTensor& x);
  torch::nn::BatchNorm1d bn{nullptr};
};
TORCH_MODULE(SparseBatchNorm);

SparseTensor relu(const SparseTensor& x);
/// Channels of tensors on the same sites (same manager and stride), in argument order.
SparseTensor cat(const SparseTensor& a, const SparseTensor& b);
/// a + b on the same sites.
SparseTensor add(const SparseTensor& a, const SparseTensor& b);

}  // namespace trussseg::learn::sparse
