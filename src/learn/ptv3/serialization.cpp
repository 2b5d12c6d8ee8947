#include "trussseg/learn/ptv3/serialization.hpp"

#include <algorithm>
#include <bit>
#include <numeric>

#include "trussseg/core/error.hpp"

namespace trussseg::learn::ptv3 {

std::string to_string(SerialOrder o) {
  switch (o) {
    case SerialOrder::z: return "z";
    case SerialOrder::z_trans: return "z-trans";
    case SerialOrder::hilbert: return "hilbert";
    case SerialOrder::hilbert_trans: return "hilbert-trans";
  }
  return "?";
}

SerialOrder parse_serial_order(const std::string& name) {
  for (SerialOrder o : kDefaultOrders)
    if (to_string(o) == name) return o;
  throw InputError("unknown serialization order '" + name + "' (z, z-trans, hilbert, hilbert-trans)");
}

namespace {

void check_depth(int depth) {
  if (depth < 1 || depth > kMaxDepth) throw InputError("serialization depth must lie in [1, 16], got " + std::to_string(depth));
}

}  // namespace

std::uint64_t z_order_code(std::uint32_t x, std::uint32_t y, std::uint32_t z, int depth) {
  check_depth(depth);
  std::uint64_t code = 0;
  // A loop over the bits: clear beats a magic-number spread here, and the serialization of a scan
  // costs far less than one attention block.
  for (int i = 0; i < depth; ++i) {
    code |= std::uint64_t((x >> i) & 1u) << (3 * i + 2);
    code |= std::uint64_t((y >> i) & 1u) << (3 * i + 1);
    code |= std::uint64_t((z >> i) & 1u) << (3 * i);
  }
  return code;
}

std::array<std::uint32_t, 3> z_order_decode(std::uint64_t code, int depth) {
  check_depth(depth);
  std::array<std::uint32_t, 3> c{0, 0, 0};
  for (int i = 0; i < depth; ++i)
    for (int a = 0; a < 3; ++a) c[std::size_t(a)] |= std::uint32_t((code >> (3 * i + 2 - a)) & 1u) << i;
  return c;
}

std::uint64_t hilbert_code(std::uint32_t x, std::uint32_t y, std::uint32_t z, int depth) {
  check_depth(depth);
  std::uint32_t X[3] = {x, y, z};
  // Skilling's AxestoTranspose, "inverse undo" sweep: for each bit Q from the top, invert the
  // lower bits of axis 0 where axis i has Q set, else exchange them with axis i's.
  for (std::uint32_t Q = 1u << (depth - 1); Q > 1; Q >>= 1) {
    const std::uint32_t P = Q - 1;
    for (int i = 0; i < 3; ++i) {
      if (X[i] & Q) {
        X[0] ^= P;
      } else {
        const std::uint32_t t = (X[0] ^ X[i]) & P;
        X[0] ^= t;
        X[i] ^= t;
      }
    }
  }
  // Interleave (bit-major, axis 0 most significant) and Gray-decode the whole string: prefix XOR
  // from the top bit down, which is Skilling's Gray step expressed on the interleaved word.
  std::uint64_t g = 0;
  for (int b = depth - 1; b >= 0; --b)
    for (int i = 0; i < 3; ++i) g = (g << 1) | ((X[i] >> b) & 1u);
  for (int s = 1; s < 64; s <<= 1) g ^= g >> s;
  return g;
}

std::array<std::uint32_t, 3> hilbert_decode(std::uint64_t code, int depth) {
  check_depth(depth);
  // Gray-encode the string, split it into axes, then Skilling's TransposetoAxes undo sweep.
  const std::uint64_t g = code ^ (code >> 1);
  std::uint32_t X[3] = {0, 0, 0};
  for (int b = depth - 1, k = 3 * depth - 1; b >= 0; --b)
    for (int i = 0; i < 3; ++i, --k) X[i] |= std::uint32_t((g >> k) & 1u) << b;
  const std::uint32_t top = 2u << (depth - 1);
  for (std::uint32_t Q = 2; Q != top; Q <<= 1) {
    const std::uint32_t P = Q - 1;
    for (int i = 2; i >= 0; --i) {
      if (X[i] & Q) {
        X[0] ^= P;
      } else {
        const std::uint32_t t = (X[0] ^ X[i]) & P;
        X[0] ^= t;
        X[i] ^= t;
      }
    }
  }
  return {X[0], X[1], X[2]};
}

std::uint64_t serial_code(SerialOrder order, std::int64_t batch, std::uint32_t x, std::uint32_t y, std::uint32_t z,
                          int depth) {
  check_depth(depth);
  if (batch < 0 || (depth * 3 + std::bit_width(std::uint64_t(batch))) > 63)
    throw InputError("serialization: batch index " + std::to_string(batch) + " does not fit above the code bits");
  if (order == SerialOrder::z_trans || order == SerialOrder::hilbert_trans) std::swap(x, y);
  const std::uint64_t c = (order == SerialOrder::z || order == SerialOrder::z_trans) ? z_order_code(x, y, z, depth)
                                                                                      : hilbert_code(x, y, z, depth);
  return (std::uint64_t(batch) << (3 * depth)) | c;
}

int serialization_depth(std::int64_t max_coordinate) {
  if (max_coordinate < 0) throw InputError("serialization: negative grid coordinate");
  const int depth = std::max(1, int(std::bit_width(std::uint64_t(max_coordinate))));
  if (depth > kMaxDepth)
    throw InputError("serialization: the grid spans more than 2^16 cells along an axis (" + std::to_string(max_coordinate) + ")");
  return depth;
}

Serialization serialize(std::span<const std::int32_t> coords, SerialOrder order, int depth) {
  check_depth(depth);
  if (coords.size() % 4 != 0) throw InputError("serialization: coordinates must be rows of (batch, x, y, z)");
  const std::size_t n = coords.size() / 4;
  const std::uint32_t limit = 1u << depth;
  Serialization s;
  s.code.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t* c = coords.data() + 4 * i;
    for (int a = 1; a < 4; ++a)
      if (c[a] < 0 || std::uint32_t(c[a]) >= limit)
        throw InputError("serialization: grid coordinate " + std::to_string(c[a]) + " outside [0, 2^" + std::to_string(depth) + ")");
    s.code[i] = serial_code(order, c[0], std::uint32_t(c[1]), std::uint32_t(c[2]), std::uint32_t(c[3]), depth);
  }
  s.order.resize(n);
  std::iota(s.order.begin(), s.order.end(), std::int64_t(0));
  // Stable, so that equal codes (duplicate voxels, which callers should not pass) keep input order.
  std::stable_sort(s.order.begin(), s.order.end(), [&](std::int64_t a, std::int64_t b) { return s.code[std::size_t(a)] < s.code[std::size_t(b)]; });
  s.inverse.resize(n);
  for (std::size_t k = 0; k < n; ++k) s.inverse[std::size_t(s.order[k])] = std::int64_t(k);
  return s;
}

}  // namespace trussseg::learn::ptv3
