// PTv3 serialization: codes against golden values (tests/goldens/serialization.py, an independent
// bit-list restatement of the published algorithms), decode round trips, Hilbert adjacency, and
// the order as a permutation with its inverse.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/ptv3/serialization.hpp"

using namespace trussseg;
using namespace trussseg::learn::ptv3;

TEST(Ptv3Serialization, CodesEqualGoldenValues) {
  std::ifstream in(std::string(TRUSSSEG_SOURCE_DIR) + "/tests/goldens/serialization.txt");
  ASSERT_TRUE(in) << "tests/goldens/serialization.txt missing";
  std::string line;
  int rows = 0;
  std::set<std::string> orders;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string name;
    int depth = 0;
    std::int64_t batch = 0;
    std::uint32_t x = 0, y = 0, z = 0;
    std::uint64_t code = 0;
    ASSERT_TRUE(ls >> name >> depth >> batch >> x >> y >> z >> code) << line;
    EXPECT_EQ(serial_code(parse_serial_order(name), batch, x, y, z, depth), code) << line;
    orders.insert(name);
    ++rows;
  }
  EXPECT_EQ(rows, 448);
  EXPECT_EQ(orders.size(), 4u);
}

TEST(Ptv3Serialization, DecodeInvertsEncode) {
  std::mt19937 rng(3);
  for (int depth : {1, 4, 9, 16}) {
    std::uniform_int_distribution<std::uint32_t> u(0, (1u << depth) - 1);
    for (int k = 0; k < 200; ++k) {
      const std::array<std::uint32_t, 3> c{u(rng), u(rng), u(rng)};
      EXPECT_EQ(z_order_decode(z_order_code(c[0], c[1], c[2], depth), depth), c);
      EXPECT_EQ(hilbert_decode(hilbert_code(c[0], c[1], c[2], depth), depth), c);
    }
  }
}

TEST(Ptv3Serialization, HilbertVisitsEveryCellOnceThroughFaceNeighbours) {
  const int depth = 3, n = 1 << depth;
  std::vector<std::array<int, 3>> at(std::size_t(n * n * n), {-1, -1, -1});
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z) {
        const std::uint64_t c = hilbert_code(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z), depth);
        ASSERT_LT(c, at.size());
        ASSERT_EQ(at[c][0], -1) << "code " << c << " twice";
        at[c] = {x, y, z};
      }
  for (std::size_t c = 1; c < at.size(); ++c)
    EXPECT_EQ(std::abs(at[c][0] - at[c - 1][0]) + std::abs(at[c][1] - at[c - 1][1]) + std::abs(at[c][2] - at[c - 1][2]), 1);
}

TEST(Ptv3Serialization, OrderIsASortingPermutationWithItsInverse) {
  // Unique voxels of two batches in shuffled input order.
  std::vector<std::int32_t> coords;
  for (int b = 0; b < 2; ++b)
    for (int x = 0; x < 6; ++x)
      for (int y = 0; y < 5; ++y)
        for (int z = 0; z < 3; ++z)
          if ((x * 7 + y * 3 + z + b) % 4 != 0) coords.insert(coords.end(), {1 - b, x, y, z});
  const std::size_t n = coords.size() / 4;
  const int depth = serialization_depth(5);
  EXPECT_EQ(depth, 3);
  for (SerialOrder o : kDefaultOrders) {
    const Serialization s = serialize(coords, o, depth);
    ASSERT_EQ(s.order.size(), n);
    std::vector<std::int64_t> seen(s.order);
    std::sort(seen.begin(), seen.end());
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i], std::int64_t(i));
    for (std::size_t k = 0; k < n; ++k) {
      EXPECT_EQ(s.inverse[std::size_t(s.order[k])], std::int64_t(k));
      if (k > 0) EXPECT_LT(s.code[std::size_t(s.order[k - 1])], s.code[std::size_t(s.order[k])]);
    }
    // Batch 0 (the rows written second) comes first along every curve.
    EXPECT_EQ(coords[4 * std::size_t(s.order[0])], 0);
    EXPECT_EQ(coords[4 * std::size_t(s.order[n - 1])], 1);
  }
}

TEST(Ptv3Serialization, DepthFromTheExtentAndRefusals) {
  EXPECT_EQ(serialization_depth(0), 1);
  EXPECT_EQ(serialization_depth(1), 1);
  EXPECT_EQ(serialization_depth(2), 2);
  EXPECT_EQ(serialization_depth(255), 8);
  EXPECT_EQ(serialization_depth(256), 9);
  EXPECT_EQ(serialization_depth(65535), 16);
  EXPECT_THROW(serialization_depth(65536), InputError);
  EXPECT_THROW(serialization_depth(-1), InputError);
  const std::vector<std::int32_t> outside{0, 8, 0, 0};
  EXPECT_THROW(serialize(outside, SerialOrder::z, 3), InputError);
  const std::vector<std::int32_t> negative{0, -1, 0, 0};
  EXPECT_THROW(serialize(negative, SerialOrder::hilbert, 3), InputError);
  EXPECT_THROW(parse_serial_order("morton"), InputError);
  for (SerialOrder o : kDefaultOrders) EXPECT_EQ(parse_serial_order(to_string(o)), o);
}
