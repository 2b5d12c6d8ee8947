#pragma once
// BatchNorm statistics recomputed for the weights they serve ("precise BN": Wu and Johnson,
// Rethinking "Batch" in BatchNorm, 2021).
//
// Training normalises with each batch's own statistics; inference with running averages that
// trail the weights by about 1 / momentum steps. A voxel network on a CPU budget trains for tens
// to hundreds of steps, on crops, while inference sees whole scans: the running averages then
// describe neither the current weights nor whole scans, and a network whose training loss falls
// scores worse and worse in inference mode (MinkUNet34C on one scan, 0.10 m: training BCE 1.94 ->
// 0.06 over 40 steps while the same scan's inference BCE rose 0.13 -> 0.21). Recomputing them over
// whole training scans, with the weights fixed, removes both gaps.
#include <torch/types.h>

#include <vector>

#include "trussseg/learn/features.hpp"
#include "trussseg/learn/model.hpp"
#include "trussseg/learn/precision.hpp"

namespace trussseg::learn {

/// Replaces the running mean and variance of every BatchNorm layer of `net` by their averages over
/// forward passes of `count` whole scans spread evenly over `scans` (each scan one pass, every
/// valid point, no augmentation), in `precision`. The weights are unchanged; `net` is left in
/// inference mode. count <= 0 or no BatchNorm layer: nothing changes.
void recompute_batchnorm_stats(SegmentationNet& net, const ModelSpec& spec, const std::vector<ScanData>& scans, int count,
                               const torch::Device& device, Precision precision);

}  // namespace trussseg::learn
