#include "annulus/rom/modal_rom.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "annulus/structure/assembly.hpp"

namespace annulus::rom {

namespace {

using structure::SparseMatrix;

// DOF group of a DOF index within a node: bending x-z, bending y-z, axial, torsion.
int dofGroup(int dof) {
  switch (dof) {
    case structure::kX:
    case structure::kSlopeX:
      return 0;
    case structure::kY:
    case structure::kSlopeY:
      return 1;
    case structure::kZ:
      return 2;
    default:
      return 3;
  }
}

int find(std::array<int, 4>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

Eigen::MatrixXd denseBlock(const SparseMatrix& a, const std::vector<int>& idx) {
  std::vector<int> pos(static_cast<std::size_t>(a.rows()), -1);
  for (std::size_t i = 0; i < idx.size(); ++i)
    pos[static_cast<std::size_t>(idx[i])] = static_cast<int>(i);
  const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < a.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(a, k); it; ++it) {
      const int r = pos[static_cast<std::size_t>(it.row())],
                c = pos[static_cast<std::size_t>(it.col())];
      if (r >= 0 && c >= 0) out(r, c) += it.value();
    }
  return out;
}

}  // namespace

std::vector<ModalRom::Group::Block> ModalRom::coupledBlocks(const Group& grp, double threshold) {
  // Connected components of the coupling graph (an edge where either projection couples two modes).
  const int r = static_cast<int>(grp.dryEigen.size());
  const double ma = grp.addedMass.cwiseAbs().maxCoeff(), g = grp.geometric.cwiseAbs().maxCoeff();
  std::vector<int> comp(static_cast<std::size_t>(r), -1);
  std::vector<Group::Block> blocks;
  for (int i = 0; i < r; ++i) {
    if (comp[static_cast<std::size_t>(i)] >= 0) continue;
    const int id = static_cast<int>(blocks.size());
    blocks.emplace_back();
    std::vector<int> stack = {i};
    comp[static_cast<std::size_t>(i)] = id;
    while (!stack.empty()) {
      const int a = stack.back();
      stack.pop_back();
      blocks.back().modes.push_back(a);
      for (int b = 0; b < r; ++b) {
        if (comp[static_cast<std::size_t>(b)] >= 0) continue;
        const bool coupled = threshold < 0 || std::abs(grp.addedMass(a, b)) > threshold * ma ||
                             std::abs(grp.geometric(a, b)) > threshold * g;
        if (coupled) {
          comp[static_cast<std::size_t>(b)] = id;
          stack.push_back(b);
        }
      }
    }
  }
  for (Group::Block& blk : blocks) {
    std::sort(blk.modes.begin(), blk.modes.end());
    if (blk.modes.size() == 1) continue;
    const Eigen::Index m = static_cast<Eigen::Index>(blk.modes.size());
    Eigen::MatrixXd A(m, m), G(m, m);
    Eigen::VectorXd lam(m);
    for (Eigen::Index p = 0; p < m; ++p) {
      lam(p) = grp.dryEigen(blk.modes[static_cast<std::size_t>(p)]);
      for (Eigen::Index q = 0; q < m; ++q) {
        A(p, q) = grp.addedMass(blk.modes[static_cast<std::size_t>(p)],
                                blk.modes[static_cast<std::size_t>(q)]);
        G(p, q) = grp.geometric(blk.modes[static_cast<std::size_t>(p)],
                                blk.modes[static_cast<std::size_t>(q)]);
      }
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> am(A);
    if (am.info() != Eigen::Success)
      throw std::runtime_error("modal ROM: added-mass projection failed");
    const Eigen::MatrixXd& V = am.eigenvectors();
    blk.massEigen = am.eigenvalues().cwiseMax(0.0);  // added mass is positive semi-definite
    blk.stiffnessRotated = V.transpose() * lam.asDiagonal() * V;
    blk.geometricRotated = V.transpose() * G * V;
  }
  return blocks;
}

namespace {

// The free DOFs of each DOF group, with groups merged where any of the matrices couples them
// (so the split into independent eigenproblems is exact, never assumed). dofsOf[g] is empty for
// a group merged into a lower one.
struct DofPartition {
  std::array<int, 4> parent = {0, 1, 2, 3};
  std::array<std::vector<int>, 4> dofsOf;
};

DofPartition partitionDofs(const structure::StructureModel& model,
                           const std::array<const SparseMatrix*, 4>& matrices) {
  DofPartition p;
  std::vector<bool> isFree(static_cast<std::size_t>(model.dofs()), true);
  for (int j : structure::constrainedDofs(model)) isFree[static_cast<std::size_t>(j)] = false;
  double scale = 0.0;
  for (const SparseMatrix* mat : matrices)
    for (int k = 0; k < mat->outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(*mat, k); it; ++it)
        scale = std::max(scale, std::abs(it.value()));
  for (const SparseMatrix* mat : matrices)
    for (int k = 0; k < mat->outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(*mat, k); it; ++it) {
        if (std::abs(it.value()) <= 1e-14 * scale) continue;
        const int gr = dofGroup(static_cast<int>(it.row()) % structure::kDofPerNode);
        const int gc = dofGroup(static_cast<int>(it.col()) % structure::kDofPerNode);
        const int a = find(p.parent, gr), b = find(p.parent, gc);
        if (a != b) p.parent[std::max(a, b)] = std::min(a, b);
      }
  for (int j = 0; j < model.dofs(); ++j)
    if (isFree[static_cast<std::size_t>(j)])
      p.dofsOf[static_cast<std::size_t>(find(p.parent, dofGroup(j % structure::kDofPerNode)))]
          .push_back(j);
  return p;
}

// Mode kind of a DOF group before merging: 0 lateral (both bending planes), 2 axial, 1 torsional.
int groupKind(int g) { return g <= 1 ? 0 : (g == 2 ? 2 : 1); }

}  // namespace

ModalRom::ModalRom(const ModalRomParameters& p, const ModalRomOptions& options)
    : options_(options) {
  // Unit loads: fluid density 1 kg/m3 (added mass per kg/m3) and 1 N of effective tension.
  const structure::StructureModel& model = p.unitModel;
  const structure::StructuralMatrices mats =
      structure::assembleStructuralMatrices(model, p.supportStiffness_N_m2, p.supportAngle_deg);
  const SparseMatrix K = mats.stiffness_N_m + mats.supportStiffness_N_m;
  const SparseMatrix& M = mats.dryMass_kg;
  const SparseMatrix& A = mats.addedMass_kg;
  const SparseMatrix G = structure::assembleGeometricStiffnessPerUnitTension(model);
  DofPartition part = partitionDofs(model, {&K, &M, &A, &G});

  std::vector<std::array<Eigen::MatrixXd, 4>> solvedBlocks;  // K, M, A, G of each group so far
  for (int g = 0; g < 4; ++g) {
    const std::vector<int>& idx = part.dofsOf[static_cast<std::size_t>(g)];
    if (idx.empty()) continue;
    std::array<Eigen::MatrixXd, 4> blocks{denseBlock(K, idx), denseBlock(M, idx),
                                          denseBlock(A, idx), denseBlock(G, idx)};
    if (reuseSolvedGroup(solvedBlocks, blocks, groupKind(g))) continue;
    const bool mergedLateralTorsion =
        find(part.parent, 0) == find(part.parent, 3) && g == find(part.parent, 0);
    solvedBlocks.push_back(blocks);
    addDryBasisGroup(blocks, mergedLateralTorsion ? 0 : groupKind(g));
  }
}

// The two bending planes usually carry identical matrices: a group equal to one solved before,
// of the same kind, reuses that group's basis.
bool ModalRom::reuseSolvedGroup(std::vector<std::array<Eigen::MatrixXd, 4>>& solvedBlocks,
                                const std::array<Eigen::MatrixXd, 4>& blocks, int kind) {
  for (std::size_t h = 0; h < solvedBlocks.size(); ++h) {
    const auto& b = solvedBlocks[h];
    if (b[0].rows() == blocks[0].rows() && b[0] == blocks[0] && b[1] == blocks[1] &&
        b[2] == blocks[2] && b[3] == blocks[3] && groups_[h].kind == kind) {
      Group copy = groups_[h];
      copy.sameAs = static_cast<int>(h);
      basisSize_ += static_cast<int>(copy.dryEigen.size());
      groups_.push_back(std::move(copy));
      solvedBlocks.push_back(b);
      return true;
    }
  }
  return false;
}

// Solves the group's dry eigenproblem K phi = Lambda M phi, keeps the lowest modes as its basis
// and projects the unit added mass and geometric stiffness on it (docs/physics.md sec. 7).
void ModalRom::addDryBasisGroup(const std::array<Eigen::MatrixXd, 4>& blocks, int kind) {
  const Eigen::MatrixXd& Kg = blocks[0];
  const Eigen::MatrixXd& Mg = blocks[1];
  const Eigen::MatrixXd& Ag = blocks[2];
  const Eigen::MatrixXd& Gg = blocks[3];
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dry(Kg, Mg);
  if (dry.info() != Eigen::Success) throw std::runtime_error("modal ROM: dry eigenproblem failed");
  const int r = std::min<int>(std::min(options_.basisModesPerGroup, kMaxBasisPerGroup),
                              static_cast<int>(Kg.rows()));
  const Eigen::MatrixXd phi = dry.eigenvectors().leftCols(r);  // M-orthonormal
  Group grp;
  grp.kind = kind;
  grp.dryEigen = dry.eigenvalues().head(r);
  grp.addedMass = phi.transpose() * Ag * phi;
  grp.geometric = phi.transpose() * Gg * phi;
  grp.addedMass = 0.5 * (grp.addedMass + grp.addedMass.transpose()).eval();
  grp.geometric = 0.5 * (grp.geometric + grp.geometric.transpose()).eval();
  grp.loadDependent =
      grp.addedMass.cwiseAbs().maxCoeff() > 0 || grp.geometric.cwiseAbs().maxCoeff() > 0;
  grp.blocks = coupledBlocks(grp, options_.decoupleThreshold);
  grp.diagStiffness = grp.dryEigen;
  grp.diagAddedMass = grp.addedMass.diagonal();
  grp.diagGeometric = grp.geometric.diagonal();
  for (std::size_t h = 0; h < groups_.size(); ++h) {
    const Group& o = groups_[h];
    if (o.dryEigen.size() == grp.dryEigen.size() && o.kind == grp.kind &&
        (o.dryEigen - grp.dryEigen).cwiseAbs().maxCoeff() <=
            1e-12 * grp.dryEigen.cwiseAbs().maxCoeff() &&
        (o.addedMass - grp.addedMass).cwiseAbs().maxCoeff() <=
            1e-12 * (1.0 + grp.addedMass.cwiseAbs().maxCoeff()) &&
        (o.geometric - grp.geometric).cwiseAbs().maxCoeff() <=
            1e-12 * (1.0 + grp.geometric.cwiseAbs().maxCoeff())) {
      grp.sameAs = static_cast<int>(h);
      break;
    }
  }
  basisSize_ += r;
  groups_.push_back(std::move(grp));
}

int ModalRom::unsortedEigenvalues(double rho, double tension, double* lambda, int* kind) const {
  using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxBasisPerGroup,
                                    kMaxBasisPerGroup>;
  int n = 0;
  std::array<int, 4> start{};
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    const Group& grp = groups_[g];
    const int r = static_cast<int>(grp.dryEigen.size());
    start[g] = n;
    if (grp.sameAs >= 0) {
      std::copy(lambda + start[static_cast<std::size_t>(grp.sameAs)],
                lambda + start[static_cast<std::size_t>(grp.sameAs)] + r, lambda + n);
    } else if (!grp.loadDependent) {
      for (int i = 0; i < r; ++i) lambda[n + i] = grp.dryEigen(i);
    } else {
      for (const Group::Block& blk : grp.blocks) {
        if (blk.modes.size() == 1) {
          const int i = blk.modes[0];
          lambda[n + i] = (grp.diagStiffness(i) + tension * grp.diagGeometric(i)) /
                          (1.0 + rho * grp.diagAddedMass(i));
          continue;
        }
        // Fixed-capacity matrices: no heap allocation on the query path.
        using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxBasisPerGroup, 1>;
        const SmallVector sc = (1.0 + rho * blk.massEigen.array()).rsqrt().matrix();
        SmallMatrix C = blk.stiffnessRotated + tension * blk.geometricRotated;
        C = sc.asDiagonal() * C * sc.asDiagonal();
        Eigen::SelfAdjointEigenSolver<SmallMatrix> es(C, Eigen::EigenvaluesOnly);
        for (std::size_t p = 0; p < blk.modes.size(); ++p)
          lambda[n + blk.modes[p]] = es.eigenvalues()(static_cast<Eigen::Index>(p));
      }
    }
    for (int i = 0; i < r; ++i) kind[n + i] = grp.kind;
    n += r;
  }
  return n;
}

int ModalRom::eigenvalues(double rho, double tension, double* lambda, int* kind) const {
  constexpr int kMax = 256;
  if (basisSize_ > kMax) throw std::runtime_error("modal ROM: basis larger than the workspace");
  const int n = unsortedEigenvalues(rho, tension, lambda, kind);
  std::pair<double, int> v[kMax];  // ascending, kinds carried along
  for (int i = 0; i < n; ++i) v[i] = {lambda[i], kind[i]};
  std::sort(v, v + n);
  for (int i = 0; i < n; ++i) {
    lambda[i] = v[i].first;
    kind[i] = v[i].second;
  }
  return n;
}

int ModalRom::naturalModes(double rho, double tension, int count, NaturalMode* out,
                           int capacity) const {
  constexpr int kMax = 256;
  double lambda[kMax];
  int kind[kMax];
  if (basisSize_ > kMax) throw std::runtime_error("modal ROM: basis larger than the workspace");
  const int n = unsortedEigenvalues(rho, tension, lambda, kind);
  static const char* const names[3] = {"lateral", "torsional", "axial"};
  // Only the lowest `count` unbuckled ones (omega^2 > 0; buckled under this effective compression
  // otherwise) are wanted: a partial sort of those.
  std::pair<double, int> v[kMax];
  int positive = 0;
  for (int i = 0; i < n; ++i)
    if (lambda[i] > 0) v[positive++] = {lambda[i], kind[i]};
  const int m = std::min({count, capacity, positive});
  if (m <= 0) return 0;
  std::partial_sort(v, v + m, v + positive);
  for (int i = 0; i < m; ++i) {
    out[i].frequency_Hz = std::sqrt(v[i].first) / (2.0 * kPi);
    out[i].kind = names[v[i].second];
  }
  return m;
}

std::vector<NaturalMode> ModalRom::naturalModes(double rho, double tension, int count) const {
  std::vector<NaturalMode> out(static_cast<std::size_t>(std::max(0, count)));
  out.resize(static_cast<std::size_t>(naturalModes(rho, tension, count, out.data(), count)));
  return out;
}

}  // namespace annulus::rom
