#include "trussseg/core/stagger.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

#include "trussseg/core/error.hpp"

namespace trussseg {

std::vector<std::size_t> destagger_order(std::uint32_t width, std::uint32_t height, std::span<const int> shifts) {
  if (shifts.empty()) throw InputError("pixel_shift_by_row: empty list");
  if (height <= 1)
    throw InputError("pixel_shift_by_row: the cloud is not organized (height " + std::to_string(height) +
                     "): only an organized scan has rows to destagger");
  if (height % shifts.size() != 0)
    throw InputError("pixel_shift_by_row: " + std::to_string(shifts.size()) + " values for " + std::to_string(height) +
                     " rows (give one per row, or a pattern whose length divides the rows)");
  std::vector<std::size_t> order(std::size_t(width) * height);
  const std::int64_t w = width;
  for (std::uint32_t u = 0; u < height; ++u) {
    const std::int64_t shift = ((shifts[u % shifts.size()] % w) + w) % w;
    const std::size_t row = std::size_t(u) * width;
    for (std::int64_t v = 0; v < w; ++v) order[row + std::size_t((v + shift) % w)] = row + std::size_t(v);
  }
  return order;
}

PointCloud permuted(const PointCloud& cloud, std::span<const std::size_t> order) {
  if (order.size() != cloud.size()) throw std::logic_error("permuted: the order is not one of this cloud's points");
  PointCloud out = cloud;
  for (std::size_t f = 0; f < cloud.fields.size(); ++f) {
    const std::size_t b = std::size_t(cloud.fields[f].spec.bytes_per_point());
    const std::uint8_t* from = cloud.fields[f].bytes.data();
    std::uint8_t* to = out.fields[f].bytes.data();
    for (std::size_t i = 0; i < order.size(); ++i) std::memcpy(to + i * b, from + order[i] * b, b);
  }
  return out;
}

}  // namespace trussseg
