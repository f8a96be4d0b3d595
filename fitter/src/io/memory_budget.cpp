// Memory limit and the check before large allocations (memory_budget.h).
#include "hshfit/memory_budget.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hsh/error.h"

namespace hshfit {

double MemoryLimitBytes() {
  double limit = INFINITY;
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) limit = static_cast<double>(pages) * static_cast<double>(page);
  for (int resource : {RLIMIT_AS, RLIMIT_DATA}) {
    struct rlimit r;
    if (::getrlimit(resource, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
      limit = std::min(limit, static_cast<double>(r.rlim_cur));
  }
  return limit;
}

std::string FormatBytes(double bytes) {
  if (!std::isfinite(bytes)) return "more than any machine has";
  const char* units[] = {"bytes", "KB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 1000 && u < 6) bytes /= 1000, ++u;
  char buf[48];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.3g %s", bytes, units[u]);
  return buf;
}

void CheckMemory(const std::string& where, const std::string& what, double bytes) {
  const double limit = MemoryLimitBytes();
  if (std::isfinite(bytes) && bytes >= 0 && bytes <= limit) return;
  throw hsh::Error(where + ": " + what + " needs about " + FormatBytes(bytes) + ", more than the " +
                   FormatBytes(limit) + " this process may use (physical memory and ulimit)");
}

}  // namespace hshfit
