#include "trussseg/learn/minkunet.hpp"

#include <torch/torch.h>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/batch_cells.hpp"

namespace trussseg::learn {

using sparse::SparseBatchNorm;
using sparse::SparseConv;
using sparse::SparseConvOptions;
using sparse::SparseTensor;

SparseBasicBlockImpl::SparseBasicBlockImpl(int in, int planes) {
  conv1_ = register_module("conv1", SparseConv(SparseConvOptions(in, planes, 3)));
  norm1_ = register_module("norm1", SparseBatchNorm(planes));
  conv2_ = register_module("conv2", SparseConv(SparseConvOptions(planes, planes, 3)));
  norm2_ = register_module("norm2", SparseBatchNorm(planes));
  if (in != planes) {
    down_ = register_module("downsample_conv", SparseConv(SparseConvOptions(in, planes, 1)));
    down_norm_ = register_module("downsample_norm", SparseBatchNorm(planes));
  }
}

SparseTensor SparseBasicBlockImpl::forward(const SparseTensor& x) {
  SparseTensor out = sparse::relu(norm1_->forward(conv1_->forward(x)));
  out = norm2_->forward(conv2_->forward(out));
  const SparseTensor residual = down_ ? down_norm_->forward(down_->forward(x)) : x;
  return sparse::relu(sparse::add(out, residual));
}

namespace {
void check_spec(const MinkUNetSpec& s) {
  const std::size_t n = s.encoder_planes.size();
  if (n == 0 || s.encoder_blocks.size() != n || s.decoder_planes.size() != n || s.decoder_blocks.size() != n)
    throw InputError("minkunet: encoder and decoder need the same number (>= 1) of plane and block entries");
  if (!(s.voxel > 0)) throw InputError("minkunet: voxel size must be positive");
}
}  // namespace

MinkUNet::Stage MinkUNet::make_stage(const std::string& name, int in, int out, bool transposed) {
  Stage s;
  SparseConvOptions o(in, out, 2);
  o.stride = 2;
  o.transposed = transposed;
  s.conv = register_module(name + "_conv", SparseConv(o));
  s.norm = register_module(name + "_norm", SparseBatchNorm(out));
  return s;
}

MinkUNet::MinkUNet(const ModelSpec& spec) : spec_(std::get<MinkUNetSpec>(spec.arch)) {
  check_spec(spec_);
  const int cin = channel_count(spec.features);
  const int n = int(spec_.encoder_planes.size());
  stem_ = register_module("stem_conv", SparseConv(SparseConvOptions(cin, spec_.stem, spec_.stem_kernel)));
  stem_norm_ = register_module("stem_norm", SparseBatchNorm(spec_.stem));
  std::vector<int> skip{spec_.stem};  // channels at stride 1, 2, 4, ...
  int inplanes = spec_.stem;
  for (int i = 0; i < n; ++i) {
    const std::string name = "encoder" + std::to_string(i);
    Stage s = make_stage(name, inplanes, inplanes, false);
    for (int b = 0; b < spec_.encoder_blocks[std::size_t(i)]; ++b) {
      s.blocks.push_back(register_module(name + "_block" + std::to_string(b), SparseBasicBlock(inplanes, spec_.encoder_planes[std::size_t(i)])));
      inplanes = spec_.encoder_planes[std::size_t(i)];
    }
    skip.push_back(inplanes);
    encoder_.push_back(std::move(s));
  }
  for (int j = 0; j < n; ++j) {
    const std::string name = "decoder" + std::to_string(j);
    const int planes = spec_.decoder_planes[std::size_t(j)];
    Stage s = make_stage(name, inplanes, planes, true);
    inplanes = planes + skip[std::size_t(n - 1 - j)];
    for (int b = 0; b < spec_.decoder_blocks[std::size_t(j)]; ++b) {
      s.blocks.push_back(register_module(name + "_block" + std::to_string(b), SparseBasicBlock(inplanes, planes)));
      inplanes = planes;
    }
    decoder_.push_back(std::move(s));
  }
  final_ = register_module("final", SparseConv(SparseConvOptions(inplanes, 1, 1).with_bias()));
}

SparseTensor MinkUNet::run_blocks(Stage& s, SparseTensor x) {
  for (auto& b : s.blocks) x = b->forward(x);
  return x;
}

torch::Tensor MinkUNet::forward_voxels(const torch::Tensor& coords, const torch::Tensor& feats) {
  auto manager = std::make_shared<sparse::CoordinateManager>(coords, feats.device());
  SparseTensor x{feats, 1, manager};
  x = sparse::relu(stem_norm_->forward(stem_->forward(x)));
  std::vector<SparseTensor> skips{x};
  for (auto& s : encoder_) {
    x = run_blocks(s, sparse::relu(s.norm->forward(s.conv->forward(x))));
    skips.push_back(x);
  }
  const std::size_t n = encoder_.size();
  for (std::size_t j = 0; j < n; ++j) {
    Stage& s = decoder_[j];
    x = sparse::relu(s.norm->forward(s.conv->forward(x)));
    x = run_blocks(s, sparse::cat(x, skips[n - 1 - j]));
  }
  return final_->forward(x).feats.squeeze(1);
}

torch::Tensor MinkUNet::forward(const PointBatch& batch) {
  // Voxels at their absolute coordinates (see CellOrigin), batch index first.
  const CellOptions o{spec_.voxel, CellOrigin::absolute, "minkunet", "voxels"};
  const BatchCells cells = batch_cells(batch, o);
  return point_scores(cells, batch, forward_voxels(cells.grid, cells.feat), o);
}

}  // namespace trussseg::learn
