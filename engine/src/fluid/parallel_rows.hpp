#pragma once
// Compressed rows built in one parallel scan, the same for any thread count: each thread collects
// the rows of its contiguous block of items, and the blocks are joined in order.
#include <algorithm>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace annulus::fluid::detail {

#ifdef _OPENMP
inline int maxThreads() { return omp_get_max_threads(); }
inline int threadId() { return omp_get_thread_num(); }
inline int threadCount() { return omp_get_num_threads(); }
#else
inline int maxThreads() { return 1; }
inline int threadId() { return 0; }
inline int threadCount() { return 1; }
#endif

// row(i, out) appends the entries of row i to out. On return entries[offsets[i] .. offsets[i+1])
// is row i; blocks is per-thread scratch kept by the caller between builds.
template <class T, class Row>
void buildRows(int n, std::vector<std::vector<T>>& blocks, std::vector<int>& offsets, std::vector<T>& entries, Row&& row) {
  offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  const int threads = maxThreads();
  if (static_cast<int>(blocks.size()) < threads) blocks.resize(static_cast<std::size_t>(threads));
  std::vector<int> blockBegin(static_cast<std::size_t>(threads), n);
  int used = 1;
#pragma omp parallel num_threads(threads)
  {
    const int t = threadId(), nt = threadCount();
#pragma omp single
    used = nt;
    const int begin = static_cast<int>(static_cast<long>(n) * t / nt);
    const int end = static_cast<int>(static_cast<long>(n) * (t + 1) / nt);
    blockBegin[static_cast<std::size_t>(t)] = begin;
    std::vector<T>& local = blocks[static_cast<std::size_t>(t)];
    local.clear();
    for (int i = begin; i < end; ++i) {
      const std::size_t before = local.size();
      row(i, local);
      offsets[static_cast<std::size_t>(i) + 1] = static_cast<int>(local.size() - before);
    }
  }
  for (int i = 0; i < n; ++i) offsets[static_cast<std::size_t>(i) + 1] += offsets[static_cast<std::size_t>(i)];
  entries.resize(static_cast<std::size_t>(offsets[static_cast<std::size_t>(n)]));
#pragma omp parallel num_threads(threads)
  for (int t = threadId(); t < used; t += threadCount()) {
    const std::vector<T>& local = blocks[static_cast<std::size_t>(t)];
    const int begin = blockBegin[static_cast<std::size_t>(t)];
    if (begin < n) std::copy(local.begin(), local.end(), entries.begin() + offsets[static_cast<std::size_t>(begin)]);
  }
}

}  // namespace annulus::fluid::detail
