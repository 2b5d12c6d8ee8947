#include "trussseg/learn/batch_cells.hpp"

#include <torch/torch.h>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/sparse/coord_hash.hpp"
#include "trussseg/learn/voxelize.hpp"

namespace trussseg::learn {

namespace {

/// The rows of a (rows, 3) float CPU tensor as points.
std::span<const Eigen::Vector3f> as_points(const torch::Tensor& coord) {
  return {reinterpret_cast<const Eigen::Vector3f*>(coord.data_ptr<float>()), std::size_t(coord.size(0))};
}

/// The coordinates as a contiguous float CPU tensor, refused where a cell coordinate (shifted or
/// not, see CellOrigin) could leave the packable range.
torch::Tensor checked_coordinates(const torch::Tensor& coord, const CellOptions& o) {
  const torch::Tensor c = coord.to(torch::kCPU, torch::kFloat32).contiguous();
  const std::int32_t limit = (o.origin == CellOrigin::scan_minimum ? sparse::kCoordLimit / 2 : sparse::kCoordLimit) - 1;
  if (c.numel() > 0 && !(c.abs().max().item<double>() / o.cell < limit))
    throw InputError(o.model + ": a point lies more than " + std::to_string(limit) + " " + o.unit + " from the origin");
  return c;
}

}  // namespace

BatchCells batch_cells(const PointBatch& batch, const CellOptions& options) {
  const torch::Tensor coord = checked_coordinates(batch.coord, options);
  BatchCells cells;
  torch::Tensor inverse = torch::empty({coord.size(0)}, torch::kInt64);
  std::int64_t* inv = inverse.data_ptr<std::int64_t>();
  for (std::size_t b = 0; b < batch.offset.size(); ++b) {
    const std::int64_t first = begin_of(batch.offset, b);
    const Voxelization v = voxelize(as_points(coord).subspan(std::size_t(first), std::size_t(batch.offset[b] - first)), options.cell);
    Eigen::Vector3i lo = Eigen::Vector3i::Zero();
    if (options.origin == CellOrigin::scan_minimum && !v.voxel.empty()) {
      lo = v.voxel[0];
      for (const auto& c : v.voxel) lo = lo.cwiseMin(c);
    }
    cells.shift.push_back(lo);
    const std::int64_t base = cells.size();
    for (const auto& c : v.voxel) cells.coords.insert(cells.coords.end(), {std::int32_t(b), c.x() - lo.x(), c.y() - lo.y(), c.z() - lo.z()});
    for (std::size_t i = 0; i < v.inverse.size(); ++i) {
      if (v.inverse[i] < 0) throw InputError(options.model + ": non-finite input coordinate");
      inv[first + std::int64_t(i)] = base + v.inverse[i];
    }
  }
  const std::int64_t n = cells.size();
  cells.grid = torch::from_blob(cells.coords.data(), {n, 4}, torch::kInt32).clone();
  const torch::TensorOptions fo = batch.feat.options();
  cells.index = inverse.to(batch.feat.device());
  const torch::Tensor count = torch::zeros({n}, fo).index_add_(0, cells.index, torch::ones({coord.size(0)}, fo));
  cells.feat = torch::zeros({n, batch.feat.size(1)}, fo).index_add_(0, cells.index, batch.feat) / count.unsqueeze(1);
  return cells;
}

torch::Tensor point_scores(const BatchCells& cells, const PointBatch& batch, const torch::Tensor& cell_score,
                           const CellOptions& options) {
  if (!batch.has_query()) return cell_score.index_select(0, cells.index);
  const torch::Tensor qcoord = checked_coordinates(batch.query_coord, options);
  const std::int64_t n = cells.size();
  sparse::CoordHashTable table{std::size_t(n)};
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int32_t* c = cells.coords.data() + 4 * i;
    table.insert(sparse::pack_coord(c[0], c[1], c[2], c[3]), std::int32_t(i));
  }
  torch::Tensor rows = torch::empty({qcoord.size(0)}, torch::kInt64);
  std::int64_t* r = rows.data_ptr<std::int64_t>();
  const auto q = as_points(qcoord);
  for (std::size_t b = 0; b < batch.query_offset.size(); ++b)
    for (std::int64_t i = begin_of(batch.query_offset, b); i < batch.query_offset[b]; ++i) {
      // The cell exactly as voxelize() computes it, shifted as the scan's encoder cells were.
      const Eigen::Vector3i c = (q[std::size_t(i)] / options.cell).array().floor().cast<int>().matrix() - cells.shift[b];
      const std::int32_t row = table.find(sparse::pack_coord(std::int32_t(b), c.x(), c.y(), c.z()));
      r[i] = row < 0 ? n : std::int64_t(row);
    }
  return torch::cat({cell_score, torch::zeros({1}, cell_score.options())}).index_select(0, rows.to(cell_score.device()));
}

}  // namespace trussseg::learn
