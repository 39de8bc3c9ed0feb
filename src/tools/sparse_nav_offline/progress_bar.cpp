#include "progress_bar.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace sparse_nav::offline {

ProgressBar::ProgressBar(std::size_t total, bool enabled)
    : total_(total), enabled_(enabled), start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

bool ProgressBar::stderrIsTerminal() { return isatty(STDERR_FILENO) == 1; }

void ProgressBar::update(std::size_t done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  draw(done);
}

void ProgressBar::draw(std::size_t done) {
  const double elapsed = std::chrono::duration<double>(last_draw_ - start_).count();
  char text[160];
  if (total_ > 0) {
    constexpr int kWidth = 30;
    const double fraction = done >= total_ ? 1.0 : static_cast<double>(done) / total_;
    const int filled = static_cast<int>(fraction * kWidth);
    const std::string bar = std::string(filled, '#') + std::string(kWidth - filled, '-');
    const double eta = done > 0 ? elapsed * (total_ - std::min(done, total_)) / done : 0.0;
    std::snprintf(text, sizeof(text), "\r[%s] %3d%%  %zu/%zu scans  %.0f s left ", bar.c_str(),
                  static_cast<int>(fraction * 100.0), done, total_, eta);
  } else {
    std::snprintf(text, sizeof(text), "\r%zu scans  %.1f s ", done, elapsed);
  }
  std::fputs(text, stderr);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (!enabled_ || !drawn_) return;
  std::fputs("\r\033[K", stderr);  // erase the bar: the summary and errors start clean
  std::fflush(stderr);
  drawn_ = false;
}

}  // namespace sparse_nav::offline
