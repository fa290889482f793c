#pragma once
// Particle loops in chunks, and compressed rows built in one parallel scan, the same for any
// thread count: the rows of each chunk of items are collected apart and joined in order.
#include <algorithm>
#include <vector>

#include "annulus/core/cache_line.hpp"

namespace annulus::fluid::detail {

// Particle loops are scheduled in chunks of this many: in a strip the fluid particles come first
// and the wall and dummy particles after them, so halves of the index range (schedule(static))
// gave one thread all the fluid and left the other waiting.
constexpr int kParticleChunk = 64;

// row(i, out) appends the entries of row i to out. On return entries[offsets[i] .. offsets[i+1])
// is row i; blocks is scratch kept by the caller between builds. The rows are collected in
// blocks of kParticleChunk items handed to the threads in turn (rows cost unevenly: fluid rows
// are full, wall rows half, dummy rows often empty) and joined in order.
template <class T, class Row>
void buildRows(int n, std::vector<CacheLinePadded<std::vector<T>>>& blocks,
               std::vector<int>& offsets, std::vector<T>& entries, Row&& row) {
  offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  const int count = (n + kParticleChunk - 1) / kParticleChunk;
  if (static_cast<int>(blocks.size()) < count) blocks.resize(static_cast<std::size_t>(count));
#pragma omp parallel for schedule(static, 1)
  for (int b = 0; b < count; ++b) {
    std::vector<T>& local = blocks[static_cast<std::size_t>(b)].value;
    local.clear();
    for (int i = b * kParticleChunk, end = std::min(n, i + kParticleChunk); i < end; ++i) {
      const std::size_t before = local.size();
      row(i, local);
      offsets[static_cast<std::size_t>(i) + 1] = static_cast<int>(local.size() - before);
    }
  }
  for (int i = 0; i < n; ++i)
    offsets[static_cast<std::size_t>(i) + 1] += offsets[static_cast<std::size_t>(i)];
  entries.resize(static_cast<std::size_t>(offsets[static_cast<std::size_t>(n)]));
#pragma omp parallel for schedule(static, 1)
  for (int b = 0; b < count; ++b) {
    const std::vector<T>& local = blocks[static_cast<std::size_t>(b)].value;
    std::copy(local.begin(), local.end(),
              entries.begin() + offsets[static_cast<std::size_t>(b) * kParticleChunk]);
  }
}

}  // namespace annulus::fluid::detail
