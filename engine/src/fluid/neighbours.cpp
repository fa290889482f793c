#include "annulus/fluid/neighbours.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "annulus/core/binary_io.hpp"
#include "annulus/core/error.hpp"
#include "fluid/parallel_rows.hpp"

namespace annulus::fluid {

namespace {

// NeighbourList::serial(): one counter for the process, so that no two lists' contents share one.
std::uint64_t nextListSerial() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}

// The cell grid of a build: cells of at least the kernel radius over the particles' bounding box,
// or over the period along a periodic axis.
struct CellGrid {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max());
  Vec3 hi = Vec3::Constant(std::numeric_limits<double>::lowest());
  std::array<int, 3> cells{1, 1, 1};
  std::array<bool, 3> wrapCells{false, false, false};
  Vec3 cellSize = Vec3::Zero();

  int count() const { return cells[0] * cells[1] * cells[2]; }
  int coord(const Vec3& p, int a, const PeriodicBox& box) const {
    int c = static_cast<int>(std::floor((p[a] - lo[a]) / cellSize[a]));
    if (box.periodic[a]) c = ((c % cells[a]) + cells[a]) % cells[a];
    return std::clamp(c, 0, cells[a] - 1);
  }
  int cellOf(const Vec3& p, const PeriodicBox& box) const {
    return coord(p, 0, box) + cells[0] * (coord(p, 1, box) + cells[1] * coord(p, 2, box));
  }
};

// The particles' bounding box. Throws when a position is non-finite, or when the particles spread
// over far more cells than there are particles: they have left the domain (a wall was crossed,
// the step diverged), and the cell grid would not fit in memory either.
void boundParticles(const std::vector<Vec3>& x, double radius_m, int dimension,
                    const PeriodicBox& box, CellGrid& g) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Vec3& p = x[i];
    if (!p.allFinite())
      throw std::runtime_error("MPS: particle " + std::to_string(i) +
                               " has a non-finite position: the fluid step diverged");
    g.lo = g.lo.cwiseMin(p);
    g.hi = g.hi.cwiseMax(p);
  }
  double cellsTotal = 1.0;
  for (int a = 0; a < dimension; ++a)
    if (!box.periodic[a]) cellsTotal *= std::max(1.0, (g.hi[a] - g.lo[a]) / radius_m + 1.0);
  const double limit = std::max(1e6, 64.0 * static_cast<double>(x.size()));
  if (cellsTotal > limit)
    throw std::runtime_error(
        "MPS: particles spread over " + formatNumber((g.hi - g.lo).head(dimension).maxCoeff()) +
        " m, " + formatNumber(cellsTotal) + " kernel cells for " + std::to_string(x.size()) +
        " particles: some left the domain (the fluid step diverged)");
}

// Cells along each axis; along a periodic one the grid spans exactly one period.
void layOutCells(double radius_m, int dimension, const PeriodicBox& box, CellGrid& g) {
  for (int a = 0; a < dimension; ++a) {
    if (box.periodic[a]) {
      if (box.length_m[a] < 2.0 * radius_m)
        throw InputError("fluid.periodicLength_m",
                         "periodic length " + formatNumber(box.length_m[a]) +
                             " m is shorter than twice the kernel radius");
      g.lo[a] = box.origin_m[a];
      g.hi[a] = box.origin_m[a] + box.length_m[a];
      g.cells[a] = static_cast<int>(std::floor(box.length_m[a] / radius_m));
      // Fewer than 3 cells would visit a cell twice through the wrap: one cell, minimum image.
      if (g.cells[a] < 3) g.cells[a] = 1;
      g.wrapCells[a] = g.cells[a] >= 3;
    } else {
      g.cells[a] = std::max(1, static_cast<int>(std::floor((g.hi[a] - g.lo[a]) / radius_m)) + 1);
    }
  }
  g.cellSize = Vec3((box.periodic[0] ? box.length_m[0] / g.cells[0] : radius_m),
                    (box.periodic[1] ? box.length_m[1] / g.cells[1] : radius_m),
                    (box.periodic[2] ? box.length_m[2] / g.cells[2] : radius_m));
}

// One row of the list: the neighbours of particle i within the radius, from the 3^d cells around
// its own (z, then y, then x; particles of a cell by index), in the cell-ordered positions.
struct RowScan {
  const std::vector<Vec3>& x;
  const std::vector<ParticleKind>* kinds;
  const PeriodicBox& box;
  const CellGrid& g;
  const std::vector<int>& cellOf;
  const std::vector<int>& cellStart;
  const std::vector<int>& cellParticles;
  const std::vector<Vec3>& sorted;
  double r2;

  template <bool periodic>
  void operator()(int i, std::vector<int>& row) const {
    if (kinds && (*kinds)[static_cast<std::size_t>(i)] == ParticleKind::Dummy) return;
    const std::array<int, 3>& cells = g.cells;
    const int c = cellOf[static_cast<std::size_t>(i)];
    const int cx = c % cells[0], cy = (c / cells[0]) % cells[1], cz = c / (cells[0] * cells[1]);
    const Vec3& xi = x[static_cast<std::size_t>(i)];
    const std::array<int, 3> cc{cx, cy, cz};
    // The wrapped cell indices along each axis, in visiting order.
    std::array<std::array<int, 3>, 3> index{};
    std::array<int, 3> count{};
    for (int a = 0; a < 3; ++a) {
      if (cells[a] == 1) {
        index[a][0] = 0;
        count[a] = 1;
        continue;
      }
      int lo3 = cc[a] - 1, hi3 = cc[a] + 1;
      if (!g.wrapCells[a]) {
        lo3 = std::max(lo3, 0);
        hi3 = std::min(hi3, cells[a] - 1);
      }
      count[a] = 0;
      for (int k = lo3; k <= hi3; ++k)
        index[a][static_cast<std::size_t>(count[a]++)] = (k + cells[a]) % cells[a];
    }
    const Vec3* xs = sorted.data();
    const int* ids = cellParticles.data();
    const int* start = cellStart.data();
    std::array<int, 27> visit{};
    int visits = 0;
    std::size_t candidates = 0;
    for (int kz = 0; kz < count[2]; ++kz)
      for (int ky = 0; ky < count[1]; ++ky)
        for (int kx = 0; kx < count[0]; ++kx) {
          const int cell = index[0][static_cast<std::size_t>(kx)] +
                           cells[0] * (index[1][static_cast<std::size_t>(ky)] +
                                       cells[1] * index[2][static_cast<std::size_t>(kz)]);
          visit[static_cast<std::size_t>(visits++)] = cell;
          candidates += static_cast<std::size_t>(start[cell + 1] - start[cell]);
        }
    // Every candidate is written to the next slot and kept only when within the radius, without
    // a branch (a third of them are, in no order a branch predicts): the same row, in the same
    // order, as appending the ones within (docs/performance-history.md, "Neighbour scans").
    const std::size_t before = row.size();
    row.resize(before + candidates);
    int* out = row.data() + before;
    std::size_t kept = 0;
    for (int v = 0; v < visits; ++v) {
      const int cell = visit[static_cast<std::size_t>(v)];
      const int end = start[cell + 1];
      for (int s = start[cell]; s < end; ++s) {
        Vec3 d;
        if constexpr (periodic)
          d = box.displacement(xi, xs[s]);
        else
          d = xs[s] - xi;
        const int id = ids[s];
        out[kept] = id;
        kept += static_cast<std::size_t>((d.squaredNorm() < r2) & (id != i));
      }
    }
    row.resize(before + kept);
  }
};

// Counting sort of the particles by cell (work.cellOf) into work.cellStart, work.cellParticles and
// their positions in cell order: a cell's scan then reads contiguous memory. The rows come out
// exactly as a scan of the positions themselves would give them (same cells, same order, same
// arithmetic).
void binParticles(const std::vector<Vec3>& x, int nCells, NeighbourWorkspace& work) {
  const int n = static_cast<int>(x.size());
  std::vector<int>& cellStart = work.cellStart;
  const std::vector<int>& cellOf = work.cellOf;
  cellStart.assign(static_cast<std::size_t>(nCells) + 1, 0);
  for (int i = 0; i < n; ++i)
    ++cellStart[static_cast<std::size_t>(cellOf[static_cast<std::size_t>(i)]) + 1];
  for (int c = 0; c < nCells; ++c)
    cellStart[static_cast<std::size_t>(c) + 1] += cellStart[static_cast<std::size_t>(c)];
  work.cellParticles.resize(static_cast<std::size_t>(n));
  std::vector<int> fill(cellStart.begin(), cellStart.end() - 1);
  for (int i = 0; i < n; ++i)
    work.cellParticles[static_cast<std::size_t>(
        fill[static_cast<std::size_t>(cellOf[static_cast<std::size_t>(i)])]++)] = i;
  std::vector<Vec3>& sorted = work.sortedPositions;
  sorted.resize(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s)
    sorted[static_cast<std::size_t>(s)] =
        x[static_cast<std::size_t>(work.cellParticles[static_cast<std::size_t>(s)])];
}

}  // namespace

void NeighbourList::build(const std::vector<Vec3>& x, double radius_m, int dimension,
                          const PeriodicBox& box, NeighbourWorkspace& work,
                          const std::vector<ParticleKind>* kinds) {
  if (kinds && kinds->size() != x.size())
    throw std::invalid_argument("NeighbourList::build: kinds and positions differ in size");
  radius_m_ = radius_m;
  serial_ = nextListSerial();
  const int n = static_cast<int>(x.size());
  CellGrid g;
  boundParticles(x, radius_m, dimension, box, g);
  layOutCells(radius_m, dimension, box, g);
  work.cellOf.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    work.cellOf[static_cast<std::size_t>(i)] = g.cellOf(x[static_cast<std::size_t>(i)], box);
  binParticles(x, g.count(), work);
  const RowScan scan{x,
                     kinds,
                     box,
                     g,
                     work.cellOf,
                     work.cellStart,
                     work.cellParticles,
                     work.sortedPositions,
                     radius_m * radius_m};
  if (box.anyPeriodic())
    detail::buildRows(n, work.blocks, offsets_, indices_,
                      [&](int i, std::vector<int>& row) { scan.operator()<true>(i, row); });
  else
    detail::buildRows(n, work.blocks, offsets_, indices_,
                      [&](int i, std::vector<int>& row) { scan.operator()<false>(i, row); });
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
  serial_ = nextListSerial();
}

}  // namespace annulus::fluid
