#pragma once
// A value that has its cache line(s) to itself. The per-block vectors of a parallel particle loop
// (fluid/parallel_rows.hpp, MpsSolver::LoadTerms) are written by different threads side by side:
// each append changes a vector's end pointer, and two vectors' headers in one 64-byte line made
// the two cores take that line from each other at every append (false sharing). Padding changes
// no value and no order: the same sums bit for bit.
#include <cstddef>

namespace annulus {

inline constexpr std::size_t kCacheLine_B = 64;

template <class T>
struct alignas(kCacheLine_B) CacheLinePadded {
  T value;
};

}  // namespace annulus
