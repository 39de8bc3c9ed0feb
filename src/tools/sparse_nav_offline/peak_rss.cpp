#include "peak_rss.hpp"

#include <sys/resource.h>

namespace sparse_nav::offline {

double peakRssMib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: KiB
}

}  // namespace sparse_nav::offline
