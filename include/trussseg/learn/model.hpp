#pragma once
// The common interface of the segmentation networks, built from their description (model_spec.hpp,
// stored in model.json so that a model directory rebuilds its own architecture).
#include <torch/nn/module.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "trussseg/learn/batch.hpp"
#include "trussseg/learn/features.hpp"
#include "trussseg/learn/mlp.hpp"
#include "trussseg/learn/model_spec.hpp"

namespace trussseg::learn {

/// A per-point binary segmentation network: logits (before the sigmoid) of the structure class for
/// every query point of the batch, shape (Q).
class SegmentationNet : public torch::nn::Module {
 public:
  virtual torch::Tensor forward(const PointBatch& batch) = 0;
  /// Whether the network wants coordinates centred per scan (PointNet++, paper §6.1.2) or raw
  /// sensor-frame coordinates (PointNet).
  virtual bool centred_input() const = 0;
};

/// Builds the network (weights initialised from libtorch's current RNG state).
std::shared_ptr<SegmentationNet> make_model(const ModelSpec& spec);

}  // namespace trussseg::learn
