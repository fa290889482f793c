#include "annulus/fluid/neighbours.hpp"

#include "annulus/core/binary_io.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "annulus/core/error.hpp"
#include "fluid/parallel_rows.hpp"

namespace annulus::fluid {

void NeighbourList::build(const std::vector<Vec3>& x, double radius_m, int dimension, const PeriodicBox& box,
                          const std::vector<ParticleKind>* kinds) {
  if (kinds && kinds->size() != x.size()) throw std::invalid_argument("NeighbourList::build: kinds and positions differ in size");
  radius_m_ = radius_m;
  const int n = static_cast<int>(x.size());
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max());
  Vec3 hi = Vec3::Constant(std::numeric_limits<double>::lowest());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Vec3& p = x[i];
    if (!p.allFinite())
      throw std::runtime_error("MPS: particle " + std::to_string(i) + " has a non-finite position: the fluid step diverged");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Particles spread over far more cells than there are particles have left the domain (a wall
  // was crossed, the step diverged); the cell grid would not fit in memory either.
  {
    double cellsTotal = 1.0;
    for (int a = 0; a < dimension; ++a)
      if (!box.periodic[a]) cellsTotal *= std::max(1.0, (hi[a] - lo[a]) / radius_m + 1.0);
    const double limit = std::max(1e6, 64.0 * static_cast<double>(x.size()));
    if (cellsTotal > limit)
      throw std::runtime_error("MPS: particles spread over " + formatNumber((hi - lo).head(dimension).maxCoeff()) +
                               " m, " + formatNumber(cellsTotal) + " kernel cells for " + std::to_string(x.size()) +
                               " particles: some left the domain (the fluid step diverged)");
  }
  std::array<int, 3> cells{1, 1, 1};
  std::array<bool, 3> wrapCells{false, false, false};
  for (int a = 0; a < dimension; ++a) {
    if (box.periodic[a]) {
      if (box.length_m[a] < 2.0 * radius_m)
        throw InputError("fluid.periodicLength_m", "periodic length " + formatNumber(box.length_m[a]) +
                                                       " m is shorter than twice the kernel radius");
      lo[a] = box.origin_m[a];
      hi[a] = box.origin_m[a] + box.length_m[a];
      cells[a] = static_cast<int>(std::floor(box.length_m[a] / radius_m));
      // Fewer than 3 cells would visit a cell twice through the wrap: one cell, minimum image.
      if (cells[a] < 3) cells[a] = 1;
      wrapCells[a] = cells[a] >= 3;
    } else {
      cells[a] = std::max(1, static_cast<int>(std::floor((hi[a] - lo[a]) / radius_m)) + 1);
    }
  }
  const int nCells = cells[0] * cells[1] * cells[2];
  const Vec3 cellSize((box.periodic[0] ? box.length_m[0] / cells[0] : radius_m),
                      (box.periodic[1] ? box.length_m[1] / cells[1] : radius_m),
                      (box.periodic[2] ? box.length_m[2] / cells[2] : radius_m));
  auto cellCoord = [&](const Vec3& p, int a) {
    int c = static_cast<int>(std::floor((p[a] - lo[a]) / cellSize[a]));
    if (box.periodic[a]) c = ((c % cells[a]) + cells[a]) % cells[a];
    return std::clamp(c, 0, cells[a] - 1);
  };
  cellOf_.resize(static_cast<std::size_t>(n));
  cellStart_.assign(static_cast<std::size_t>(nCells) + 1, 0);
  for (int i = 0; i < n; ++i) {
    const Vec3& p = x[static_cast<std::size_t>(i)];
    const int c = cellCoord(p, 0) + cells[0] * (cellCoord(p, 1) + cells[1] * cellCoord(p, 2));
    cellOf_[static_cast<std::size_t>(i)] = c;
    ++cellStart_[static_cast<std::size_t>(c) + 1];
  }
  for (int c = 0; c < nCells; ++c) cellStart_[static_cast<std::size_t>(c) + 1] += cellStart_[static_cast<std::size_t>(c)];
  cellParticles_.resize(static_cast<std::size_t>(n));
  {
    std::vector<int> fill(cellStart_.begin(), cellStart_.end() - 1);
    for (int i = 0; i < n; ++i) cellParticles_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cellOf_[static_cast<std::size_t>(i)])]++)] = i;
  }
  const double r2 = radius_m * radius_m;
  // Positions in cell order: a cell's scan reads contiguous memory. The rows come out exactly as a
  // scan of x itself would give them (same cells, same order, same arithmetic).
  std::vector<Vec3>& sorted = sortedPositions_;
  sorted.resize(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s) sorted[static_cast<std::size_t>(s)] = x[static_cast<std::size_t>(cellParticles_[static_cast<std::size_t>(s)])];
  const bool anyPeriodic = box.periodic[0] || box.periodic[1] || box.periodic[2];
  // Visit the 3^d cells around particle i (z, then y, then x; particles of a cell by index),
  // appending each neighbour within the radius to row.
  auto visit = [&](int i, std::vector<int>& row, auto periodicTag) {
    constexpr bool periodic = decltype(periodicTag)::value;
    if (kinds && (*kinds)[static_cast<std::size_t>(i)] == ParticleKind::Dummy) return;
    const int c = cellOf_[static_cast<std::size_t>(i)];
    const int cx = c % cells[0], cy = (c / cells[0]) % cells[1], cz = c / (cells[0] * cells[1]);
    const Vec3& xi = x[static_cast<std::size_t>(i)];
    const std::array<int, 3> cc{cx, cy, cz};
    // The wrapped cell indices along each axis, in visiting order.
    std::array<std::array<int, 3>, 3> index{};
    std::array<int, 3> count{};
    for (int a = 0; a < 3; ++a) {
      if (cells[a] == 1) { index[a][0] = 0; count[a] = 1; continue; }
      int lo3 = cc[a] - 1, hi3 = cc[a] + 1;
      if (!wrapCells[a]) { lo3 = std::max(lo3, 0); hi3 = std::min(hi3, cells[a] - 1); }
      count[a] = 0;
      for (int k = lo3; k <= hi3; ++k) index[a][static_cast<std::size_t>(count[a]++)] = (k + cells[a]) % cells[a];
    }
    const Vec3* xs = sorted.data();
    const int* ids = cellParticles_.data();
    const int* start = cellStart_.data();
    for (int kz = 0; kz < count[2]; ++kz)
      for (int ky = 0; ky < count[1]; ++ky)
        for (int kx = 0; kx < count[0]; ++kx) {
          const int cell = index[0][static_cast<std::size_t>(kx)] +
                           cells[0] * (index[1][static_cast<std::size_t>(ky)] + cells[1] * index[2][static_cast<std::size_t>(kz)]);
          const int end = start[cell + 1];
          for (int s = start[cell]; s < end; ++s) {
            Vec3 d;
            if constexpr (periodic) d = box.displacement(xi, xs[s]);
            else d = xs[s] - xi;
            if (d.squaredNorm() < r2 && ids[s] != i) row.push_back(ids[s]);
          }
        }
  };
  if (anyPeriodic)
    detail::buildRows(n, blocks_, offsets_, indices_, [&](int i, std::vector<int>& row) { visit(i, row, std::true_type{}); });
  else
    detail::buildRows(n, blocks_, offsets_, indices_, [&](int i, std::vector<int>& row) { visit(i, row, std::false_type{}); });
}

void NeighbourList::save(core::BinaryWriter& out) const {
  out.pod(radius_m_);
  out.vec(offsets_);
  out.vec(indices_);
}

void NeighbourList::load(core::BinaryReader& in) {
  in.pod(radius_m_);
  in.vec(offsets_);
  in.vec(indices_);
}

}  // namespace annulus::fluid
