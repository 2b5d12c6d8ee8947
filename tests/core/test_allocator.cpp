// retain_freed_memory() must take effect on glibc (a missing feature macro once compiled it to a
// no-op): after it, freeing and reallocating scan-sized buffers takes no new page faults.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstddef>
#include <cstring>
#include <memory>
#include <vector>

#include "trussseg/core/allocator.hpp"

namespace {

[[maybe_unused]] long minor_faults() {  // unused where the test skips itself
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

}  // namespace

TEST(Allocator, RetainedBuffersAreReusedWithoutPageFaults) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer brings its own allocator";
#elif defined(__GLIBC__)
  ASSERT_TRUE(trussseg::retain_freed_memory());
  // A scan's worth of buffers of a few MB each, allocated, touched and freed per "scan". With
  // glibc's default policy this pattern takes ~9000 page faults per 4 rounds (measured).
  auto scan = [] {
    std::vector<std::unique_ptr<char[]>> buffers;
    for (std::size_t mb : {1u, 2u, 3u, 1u, 2u}) {
      buffers.emplace_back(new char[mb << 20]);
      std::memset(buffers.back().get(), 1, mb << 20);
    }
  };
  scan();
  scan();
  const long before = minor_faults();
  for (int round = 0; round < 4; ++round) scan();
  EXPECT_LT(minor_faults() - before, 200);
#else
  GTEST_SKIP() << "no allocator control on this C library";
#endif
}
