#pragma once
// Even decimation of a sequence to a bounded number of elements, e.g. a long trajectory shown as
// a Path: bounded message size and copy time however long the run.

#include <cstddef>
#include <vector>

namespace sparse_nav::core {

/// Indices into a sequence of `n` elements, ascending, at most `max_count` of them (max_count
/// >= 1), evenly spaced and always ending with the last element (n - 1): every k-th element
/// counted back from the last, k = ceil(n / max_count). All of them when n <= max_count.
inline std::vector<std::size_t> decimatedIndices(std::size_t n, std::size_t max_count) {
  std::vector<std::size_t> indices;
  if (n == 0 || max_count == 0) return indices;
  const std::size_t every = (n + max_count - 1) / max_count;
  indices.reserve((n + every - 1) / every);
  for (std::size_t i = (n - 1) % every; i < n; i += every) indices.push_back(i);
  return indices;
}

}  // namespace sparse_nav::core
