// How much memory this process may use, and a check made before large
// allocations, so that a request that cannot fit ends in one clear message
// naming what needed the memory and how much, instead of std::bad_alloc (or
// the kernel's OOM killer) half-way through.
#pragma once

#include <cstdint>
#include <string>

namespace hshfit {

// The smallest of physical memory (sysconf) and the address-space and data
// limits (RLIMIT_AS, RLIMIT_DATA, e.g. `ulimit -v`), in bytes.
double MemoryLimitBytes();

// "12.3 GB", "850 MB", "4 KB": a size for messages.
std::string FormatBytes(double bytes);

// Throws hsh::Error "<where>: <what> needs about <bytes>, more than the <limit>
// this process may use" when `bytes` exceeds MemoryLimitBytes(). `bytes` is
// an estimate of the allocation about to be made (callers state what it
// counts); a non-finite or negative estimate counts as too large.
void CheckMemory(const std::string& where, const std::string& what, double bytes);

}  // namespace hshfit
