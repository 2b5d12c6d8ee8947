#pragma once
// The grid cells of a batch of scans, for the networks that see cells instead of points
// (MinkUNet34C's voxels, Point Transformer V3's grid): each scan quantised by learn/voxelize, the
// mean input features of each occupied cell, and the way back from cell scores to point scores.
// The two models quantise the same way and differ only in where a scan's cell coordinates start
// (CellOrigin).
#include <torch/types.h>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "trussseg/learn/batch.hpp"

namespace trussseg::learn {

/// Where a scan's cell coordinates start.
enum class CellOrigin {
  /// floor(p / cell) as it is (MinkUNet34C). A stride-2 convolution pools cells 2k and 2k + 1:
  /// shifting a scan by its lowest cell would pair them differently and change the network's
  /// output for the same scan.
  absolute,
  /// floor(p / cell) less the scan's smallest cell on each axis, so that every coordinate is >= 0
  /// (Point Transformer V3: its serialization codes take non-negative coordinates, as Pointcept's
  /// GridSample makes them). The shifted coordinates span twice the absolute ones' range, so the
  /// points must lie within half the packable range of the origin.
  scan_minimum,
};

struct CellOptions {
  float cell = 0.05f;                        ///< cell edge (m)
  CellOrigin origin = CellOrigin::absolute;  ///< see CellOrigin
  std::string model = "cells";               ///< names the model in error messages ("minkunet")
  std::string unit = "cells";                ///< what the messages call a cell ("voxels")
};

/// The occupied cells of a batch. Cells of each scan come in the order of their first point;
/// scans in batch order.
struct BatchCells {
  std::vector<std::int32_t> coords;     ///< (n, 4) row-major: scan, x, y, z
  std::vector<Eigen::Vector3i> shift;   ///< per scan: the cell subtracted (zero for absolute)
  torch::Tensor grid;                   ///< coords as an (n, 4) int32 CPU tensor
  torch::Tensor index;                  ///< (M) int64, on the features' device: each encoder point's cell
  torch::Tensor feat;                   ///< (n, C): the mean of the features of each cell's points
  std::int64_t size() const { return std::int64_t(coords.size() / 4); }
};

/// Cells of the encoder points (batch.coord, batch.feat, batch.offset). Throws InputError naming
/// options.model for a non-finite coordinate or a point beyond the range packed coordinates hold
/// (learn/sparse/coord_hash.hpp).
BatchCells batch_cells(const PointBatch& batch, const CellOptions& options);

/// Scores per point from scores per cell (`cell_score`, (n), on the features' device): each query
/// point (batch.qcoord()) scores as its cell; one in no occupied cell (possible only when the
/// encoder saw a subsample of the scan) scores 0. Without separate query points, the encoder
/// points'. `options` must be those `cells` were made with.
torch::Tensor point_scores(const BatchCells& cells, const PointBatch& batch, const torch::Tensor& cell_score,
                           const CellOptions& options);

}  // namespace trussseg::learn
