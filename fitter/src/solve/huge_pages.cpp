#include "internal/huge_pages.h"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace hshfit::internal {

void AdviseHugePages(Eigen::MatrixXd& m) {
  const std::size_t bytes = static_cast<std::size_t>(m.size()) * sizeof(double);
  if (bytes < kHugePageMinBytes) return;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // The whole pages inside the storage (madvise wants a page-aligned start).
  const std::uintptr_t page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(m.data()) + page - 1) / page * page;
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(m.data()) + bytes) / page * page;
  if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only
#endif
}

}  // namespace hshfit::internal
