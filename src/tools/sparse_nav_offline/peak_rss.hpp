#pragma once
// Peak resident memory of this process, as stats.json reports it.

namespace sparse_nav::offline {

/// getrusage's ru_maxrss in MiB (Linux reports KiB).
double peakRssMib();

}  // namespace sparse_nav::offline
