// AdviseHugePages (internal/huge_pages.h): the advice reaches the kernel for
// a large matrix (its mapping becomes eligible for transparent huge pages)
// and never changes values or sizes; small matrices are left alone.
#include "internal/huge_pages.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

namespace hshfit {
namespace {

// The kernel's THP mode ("[madvise]" etc.), "" when it has none.
std::string ThpMode() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string s;
  std::getline(f, s);
  return s;
}

// The THPeligible flag of the mapping holding address p in /proc/self/smaps
// (-1 when not found).
int ThpEligible(const void* p) {
  std::ifstream f("/proc/self/smaps");
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  std::string line;
  bool inside = false;
  while (std::getline(f, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = a >= lo && a < hi;
      continue;
    }
    if (inside && line.rfind("THPeligible:", 0) == 0) return std::stoi(line.substr(12));
  }
  return -1;
}

TEST(HugePages, LargeMatricesAreAdvisedAndKeepTheirValues) {
  const std::string mode = ThpMode();
  if (mode.find("[madvise]") == std::string::npos)
    GTEST_SKIP() << "transparent huge pages are not in madvise mode here (" << mode << ")";
  // 64 MB: well above kHugePageMinBytes and above glibc's mmap threshold, so
  // a mapping of its own whose eligibility nothing else sets.
  // The middle of the storage: madvise splits the mapping at whole pages,
  // and the first (partial) page stays as it was.
  Eigen::MatrixXd big(4096, 2048);
  const double* middle = big.data() + big.size() / 2;
  ASSERT_EQ(ThpEligible(middle), 0) << "a fresh mapping is not eligible in madvise mode";
  internal::AdviseHugePages(big);
  EXPECT_EQ(ThpEligible(middle), 1);
  big.setConstant(2.5);
  EXPECT_EQ(big.rows(), 4096);
  EXPECT_EQ(big.cols(), 2048);
  EXPECT_EQ(big.minCoeff(), 2.5);
  EXPECT_EQ(big.maxCoeff(), 2.5);
}

TEST(HugePages, SmallMatricesAreLeftAlone) {
  Eigen::MatrixXd small = Eigen::MatrixXd::Constant(3, 4, 1.25);
  internal::AdviseHugePages(small);
  EXPECT_EQ(small, Eigen::MatrixXd::Constant(3, 4, 1.25));
  Eigen::MatrixXd empty;
  internal::AdviseHugePages(empty);
  EXPECT_EQ(empty.size(), 0);
}

}  // namespace
}  // namespace hshfit
