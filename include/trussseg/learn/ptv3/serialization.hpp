#pragma once
// Serialization of Point Transformer V3 (Wu et al., CVPR 2024): voxels ordered along space-filling
// curves of their integer grid coordinates, so that runs of consecutive points are spatial patches.
// Codes are bit for bit those of Pointcept (pointcept/models/utils/serialization): tests compare
// them with golden values (tests/goldens/serialization.py, an independent restatement).
//
// Plain C++ (no libtorch): the network wraps the permutations in tensors.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace trussseg::learn::ptv3 {

/// The four curves of PTv3: Z-order and Hilbert, and their "trans" variants (x and y swapped before
/// encoding, so that the curve's first split is along the other horizontal axis).
enum class SerialOrder { z, z_trans, hilbert, hilbert_trans };

/// PTv3's default: ("z", "z-trans", "hilbert", "hilbert-trans").
inline constexpr std::array<SerialOrder, 4> kDefaultOrders{SerialOrder::z, SerialOrder::z_trans, SerialOrder::hilbert,
                                                           SerialOrder::hilbert_trans};

/// "z" | "z-trans" | "hilbert" | "hilbert-trans".
std::string to_string(SerialOrder o);
/// Throws InputError on any other name.
SerialOrder parse_serial_order(const std::string& name);

/// Codes hold 3 * depth coordinate bits; 16 is OCNN's and Pointcept's limit (48 bits), leaving the
/// 15 high bits of a signed 64-bit code for the batch index.
inline constexpr int kMaxDepth = 16;

/// Morton code: bit i of x, y, z at bits 3i + 2, 3i + 1, 3i. Coordinates in [0, 2^depth).
std::uint64_t z_order_code(std::uint32_t x, std::uint32_t y, std::uint32_t z, int depth);
std::array<std::uint32_t, 3> z_order_decode(std::uint64_t code, int depth);
/// Hilbert index (Skilling's transform, 2004): consecutive indices are face-adjacent cells.
std::uint64_t hilbert_code(std::uint32_t x, std::uint32_t y, std::uint32_t z, int depth);
std::array<std::uint32_t, 3> hilbert_decode(std::uint64_t code, int depth);

/// The code of one voxel in `order`, batch index in the bits above 3 * depth.
std::uint64_t serial_code(SerialOrder order, std::int64_t batch, std::uint32_t x, std::uint32_t y, std::uint32_t z,
                          int depth);

/// The depth that holds every coordinate: bit length of the largest (at least 1, so that a scan of
/// one voxel still has a curve). Throws InputError for negative coordinates or beyond kMaxDepth.
int serialization_depth(std::int64_t max_coordinate);

/// One order of a set of voxels: their codes, the permutation that sorts them (order[k] = the row at
/// position k along the curve) and its inverse (inverse[row] = position).
struct Serialization {
  std::vector<std::uint64_t> code;
  std::vector<std::int64_t> order, inverse;
};

/// `coords`: N rows of (batch, x, y, z), x, y, z >= 0 (grid coordinates relative to the scan's
/// minimum, as Pointcept's grid sampling makes them), unique per batch. Codes then are unique, and
/// the order sorts by batch first. Throws InputError on negative or too large coordinates.
Serialization serialize(std::span<const std::int32_t> coords, SerialOrder order, int depth);

}  // namespace trussseg::learn::ptv3
