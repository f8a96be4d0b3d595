// Private: independent tasks 0 .. n-1 on up to `threads` threads (each task
// on one thread, taken in order as threads come free), with OpenBLAS
// single-threaded inside (internal/blas_threads.h), so that a task's result
// does not depend on how many run at once. The first exception (by task
// number) is rethrown once every task has ended.
#pragma once

#include <functional>

namespace hshfit::internal {

void ParallelFor(int n, int threads, const std::function<void(int)>& task);

}  // namespace hshfit::internal
