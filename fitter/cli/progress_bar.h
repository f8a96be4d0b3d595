// A progress bar on stderr for long fits: drawn only when stderr is a
// terminal and not --quiet; silent otherwise (pipes, CI, files).
#pragma once

#include <string>

namespace hshfit::cli {

class ProgressBar {
 public:
  explicit ProgressBar(bool quiet);
  ~ProgressBar();
  void Update(const std::string& stage, double fraction);
  // Erases the bar (before the summary is printed).
  void Clear();
  bool active() const { return active_; }

 private:
  bool active_;
  std::string last_;
};

}  // namespace hshfit::cli
