#pragma once
// Cell-linked-list neighbour search (cell size = search radius), periodic axes by minimum image.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "annulus/core/cache_line.hpp"
#include "annulus/fluid/particles.hpp"

namespace annulus::core {
class BinaryWriter;
class BinaryReader;
}  // namespace annulus::core

namespace annulus::fluid {

struct PeriodicBox {
  std::array<bool, 3> periodic{false, false, false};
  Vec3 origin_m = Vec3::Zero();
  Vec3 length_m = Vec3::Zero();

  bool anyPeriodic() const { return periodic[0] || periodic[1] || periodic[2]; }
  // x_j - x_i with the minimum-image convention on periodic axes. Positions are kept wrapped into
  // the box (wrap), so one shift is nearly always enough.
  Vec3 displacement(const Vec3& xi, const Vec3& xj) const {
    // No periodic axis (every annulus strip): returned before the per-axis loop, whose indexing
    // kept the vector on the stack in the pair loops. The same numbers.
    if (!anyPeriodic()) return xj - xi;
    Vec3 d = xj - xi;
    for (int a = 0; a < 3; ++a)
      if (periodic[a]) {
        const double half = 0.5 * length_m[a];
        if (d[a] >= half)
          d[a] -= length_m[a];
        else if (d[a] < -half)
          d[a] += length_m[a];
        if (std::abs(d[a]) > half)
          d[a] -= length_m[a] * std::round(d[a] / length_m[a]);  // not wrapped
      }
    return d;
  }
  void wrap(Vec3& x) const {
    for (int a = 0; a < 3; ++a)
      if (periodic[a])
        x[a] = origin_m[a] + (x[a] - origin_m[a]) -
               length_m[a] * std::floor((x[a] - origin_m[a]) / length_m[a]);
  }
};

// The working arrays of a neighbour build (cells, the particles in cell order and their positions,
// per-thread rows), filled anew by every build: kept by the caller between builds for their
// capacity, never part of a list's (or a solver state's) value.
struct NeighbourWorkspace {
  std::vector<int> cellOf, cellStart, cellParticles;
  std::vector<Vec3> sortedPositions;
  std::vector<CacheLinePadded<std::vector<int>>> blocks;
};

// Compressed rows: the neighbours of particle i are indices[offsets[i] .. offsets[i+1]), i
// excluded.
class NeighbourList {
 public:
  // kinds given: the rows of dummy particles are left empty (they are only ever neighbours; in an
  // annulus strip they are half the particles). Every particle is still found as a neighbour.
  void build(const std::vector<Vec3>& position_m, double radius_m, int dimension,
             const PeriodicBox& box, NeighbourWorkspace& work,
             const std::vector<ParticleKind>* kinds = nullptr);
  // A one-off build with a workspace of its own.
  void build(const std::vector<Vec3>& position_m, double radius_m, int dimension,
             const PeriodicBox& box, const std::vector<ParticleKind>* kinds = nullptr) {
    NeighbourWorkspace work;
    build(position_m, radius_m, dimension, box, work, kinds);
  }
  const std::vector<int>& offsets() const { return offsets_; }
  const std::vector<int>& indices() const { return indices_; }
  double radius_m() const { return radius_m_; }
  // Names this list's content: unique to each build and each load within the process (a copy
  // keeps it), never 0. Work derived from the rows in their order (MpsSolver's viscous pairs) is
  // the same for lists of the same serial.
  std::uint64_t serial() const { return serial_; }
  // The list itself (radius and rows; the cell arrays are rebuilt by the next build), for a
  // checkpoint: a list is the neighbour order the sums run in, so a resumed run needs it whole.
  void save(core::BinaryWriter& out) const;
  void load(core::BinaryReader& in);

 private:
  double radius_m_ = 0.0;
  std::vector<int> offsets_, indices_;
  std::uint64_t serial_ = 0;
};

}  // namespace annulus::fluid
