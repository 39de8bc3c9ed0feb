#pragma once
// A one-line progress bar on stderr for long runs. It is drawn only when stderr is a terminal,
// so logs of scripted runs and CI stay free of carriage returns.

#include <chrono>
#include <cstddef>

namespace sparse_nav::offline {

class ProgressBar {
 public:
  /// `total` = 0 means unknown (then only the count and rate are shown).
  ProgressBar(std::size_t total, bool enabled);
  ~ProgressBar();  ///< clears the line, so what follows starts in column 0
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Redraws at most ten times a second: the bar must not cost measurable time per scan.
  void update(std::size_t done);
  void finish();

  /// isatty(2).
  static bool stderrIsTerminal();

 private:
  void draw(std::size_t done);

  std::size_t total_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace sparse_nav::offline
