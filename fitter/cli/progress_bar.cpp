#include "progress_bar.h"

#include <unistd.h>

#include <cstdio>

namespace hshfit::cli {

ProgressBar::ProgressBar(bool quiet) : active_(!quiet && ::isatty(STDERR_FILENO)) {}

ProgressBar::~ProgressBar() { Clear(); }

void ProgressBar::Clear() {
  if (active_ && !last_.empty()) std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  last_.clear();
}

void ProgressBar::Update(const std::string& stage, double fraction) {
  if (!active_) return;
  const int width = 30, filled = static_cast<int>(fraction * width + 0.5);
  std::string bar(filled, '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "\r\033[K%-20s [%s] %3d%%", stage.c_str(), bar.c_str(), static_cast<int>(fraction * 100 + 0.5));
  std::fflush(stderr);
  last_ = stage;
}

}  // namespace hshfit::cli
