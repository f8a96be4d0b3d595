// Private: transparent huge pages for large matrices about to be filled.
//
// A fresh matrix of tens or hundreds of MB (a fold design, the plausibility
// set's pair design) is mapped by the allocator page by page on first
// touch; on this project's virtual machines each 4 KB page fault costs
// microseconds, so filling a 1e5 x 504 design took as long in the kernel as
// evaluating the basis (docs/PERFORMANCE.md, "fit --auto"). Advising the
// kernel (madvise MADV_HUGEPAGE, honoured when
// /sys/kernel/mm/transparent_hugepage/enabled is "madvise" or "always")
// maps such a block 2 MB at a time: 512 times fewer faults. The values are
// untouched; elsewhere, or for small matrices, this does nothing.
#pragma once

#include <Eigen/Core>

namespace hshfit::internal {

// Advises huge pages for the storage of m (call after sizing it, before
// writing it); a no-op below kHugePageMinBytes or without madvise.
constexpr std::size_t kHugePageMinBytes = std::size_t(8) << 20;
void AdviseHugePages(Eigen::MatrixXd& m);

}  // namespace hshfit::internal
