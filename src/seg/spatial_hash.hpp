#pragma once
// Private helper: integer cell keys and an open-addressing map from cell key to a dense id.
// std::unordered_map allocates a node per cell; this keeps a scan's voxelization and density
// queries inside two flat arrays.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace trussseg::detail {

/// 21 bits per axis: +-1e6 cells, i.e. +-100 km at 0.1 m, far beyond any LiDAR range.
inline std::uint64_t cell_key(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
  constexpr std::int64_t off = 1 << 20;
  constexpr std::uint64_t mask = (1u << 21) - 1;
  return (std::uint64_t(ix + off) & mask) | ((std::uint64_t(iy + off) & mask) << 21) |
         ((std::uint64_t(iz + off) & mask) << 42);
}

/// Cell index along one axis, clamped to +-2^30: converting a float beyond int's range is
/// undefined behaviour (a corrupt scan with 1e20 m coordinates, or a leaf of 1e-30 m), and a
/// clamped index still keeps cell_key() and the neighbour offsets (+-1) within int64 and int.
/// Within range the value is exactly the unclamped floor, so real scans are unaffected.
/// The floor is taken through the truncating conversion, not std::floor (which SSE2 code expands
/// into a longer sequence, three per point): within +-2^30 truncation is defined, a float of
/// magnitude 2^23 or more is an integer (so t == v), and below that t is exact as a float, so
/// float(t) > v exactly when v is negative and not an integer. The clamping tests on v equal
/// those on floor(v): +-2^30 are integers.
inline int cell_index(float v) {
  constexpr float lim = 1073741824.0f;  // 2^30
  if (!(v > -lim)) return v != v ? 0 : -(1 << 30);  // NaN: any cell; callers pass finite points
  if (!(v < lim)) return 1 << 30;
  const int t = int(v);
  return t - int(float(t) > v);
}

inline Eigen::Vector3i cell_of(const Eigen::Vector3f& p, float inv_leaf) {
  return Eigen::Vector3i(cell_index(p.x() * inv_leaf), cell_index(p.y() * inv_leaf), cell_index(p.z() * inv_leaf));
}

class CellMap {
 public:
  explicit CellMap(std::size_t expected) {
    std::size_t cap = 16;
    while (cap < expected * 2) cap <<= 1;
    keys_.assign(cap, kEmpty);
    ids_.assign(cap, -1);
    mask_ = cap - 1;
  }
  /// Dense id of `key`, inserting it with id = current size if new.
  std::int32_t insert(std::uint64_t key) {
    if (std::size_t(size_ + 1) * 2 > keys_.size()) grow();
    std::size_t h = hash(key);
    while (true) {
      if (keys_[h] == key) return ids_[h];
      if (keys_[h] == kEmpty) {
        keys_[h] = key;
        ids_[h] = size_++;
        return ids_[h];
      }
      h = (h + 1) & mask_;
    }
  }
  /// -1 if absent.
  std::int32_t find(std::uint64_t key) const {
    std::size_t h = hash(key);
    while (true) {
      if (keys_[h] == key) return ids_[h];
      if (keys_[h] == kEmpty) return -1;
      h = (h + 1) & mask_;
    }
  }
  std::int32_t size() const { return size_; }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
  std::size_t hash(std::uint64_t k) const {
    k ^= k >> 29;
    k *= 0xbf58476d1ce4e5b9ull;
    k ^= k >> 32;
    return std::size_t(k) & mask_;
  }
  void grow() {
    std::vector<std::uint64_t> old_keys = std::move(keys_);
    std::vector<std::int32_t> old_ids = std::move(ids_);
    keys_.assign(old_keys.size() * 2, kEmpty);
    ids_.assign(old_keys.size() * 2, -1);
    mask_ = keys_.size() - 1;
    for (std::size_t s = 0; s < old_keys.size(); ++s) {
      if (old_keys[s] == kEmpty) continue;
      std::size_t h = hash(old_keys[s]);
      while (keys_[h] != kEmpty) h = (h + 1) & mask_;
      keys_[h] = old_keys[s];
      ids_[h] = old_ids[s];
    }
  }
  std::vector<std::uint64_t> keys_;
  std::vector<std::int32_t> ids_;
  std::size_t mask_ = 0;
  std::int32_t size_ = 0;
};

}  // namespace trussseg::detail
