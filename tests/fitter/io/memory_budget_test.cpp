// The memory check before large allocations (memory_budget.h).
#include "hshfit/memory_budget.h"

#include <gtest/gtest.h>

#include <cmath>

#include "io_test_util.h"

namespace hshfit {
namespace {

TEST(MemoryBudget, BadInputTooLargeIsRefusedWithTheSizes) {
  const double limit = MemoryLimitBytes();
  ASSERT_GT(limit, 1e6);  // any machine that runs the suite has more than 1 MB
  EXPECT_NO_THROW(CheckMemory("f.h5", "reading", 1000));
  EXPECT_NO_THROW(CheckMemory("f.h5", "reading", limit));
  testing::ExpectError([&] { CheckMemory("f.h5", "reading 3 samples", 2 * limit); },
                       {"f.h5: reading 3 samples needs about ", "more than the ", FormatBytes(limit)});
  testing::ExpectError([] { CheckMemory("f.h5", "x", NAN); }, {"f.h5: x needs about"});
  testing::ExpectError([] { CheckMemory("f.h5", "x", -1); }, {"f.h5: x needs about"});
  EXPECT_EQ(FormatBytes(512), "512 bytes");
  EXPECT_EQ(FormatBytes(973e9), "973 GB");
  EXPECT_EQ(FormatBytes(1.5e3), "1.5 KB");
}

}  // namespace
}  // namespace hshfit
