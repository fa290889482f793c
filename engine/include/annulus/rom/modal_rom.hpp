#pragma once
// Modal ROM (docs/design.md "Reduced-order model"): dry modes of the string computed once per
// geometry from the structure module's FE matrices; at query time the fluid added mass
// (internal + confined annulus, linear in the fluid density) and the geometric stiffness of the
// effective tension (linear in it: feed force and internal pump pressure) are projected on that
// basis and the small eigenproblem is solved (Rayleigh-Ritz):
//   (Lambda + T Phi^T Kg1 Phi) q = omega^2 (I + rho Phi^T Ma1 Phi) q
// with Kg1 the geometric stiffness per newton of tension and Ma1 the added mass per kg/m3.
// The FE problem separates by DOF group (bending x-z, bending y-z, axial, torsion) when the
// matrices do not couple them; the ROM detects that and keeps one small problem per group, and
// solves identical groups (the two bending planes without an anisotropic support) once.
// The ROM reads only ModalRomParameters, built from a scenario in
// annulus/rom/parameters_from_scenario.hpp (modalRomParametersFromScenario, modalRomFromScenario,
// and the FE model and effective tension of a scenario).
#include <Eigen/Dense>
#include <array>
#include <string>
#include <vector>

#include "annulus/model/prediction.hpp"
#include "annulus/structure/model.hpp"

namespace annulus::rom {

inline constexpr int kMaxBasisPerGroup = 32;

struct ModalRomOptions {
  int basisModesPerGroup = 12;  // dry modes kept per DOF group (at most kMaxBasisPerGroup)
  int elements = 60;  // FE mesh of the modal model (the scenario's own count is for dynamics)
  // Basis modes whose projected added mass and geometric stiffness couple them by less than this
  // fraction of the largest entry are solved as separate blocks (a uniform string's sine modes
  // diagonalise both: each mode is then its own 1x1 problem). Dropping a coupling c shifts the
  // eigenvalues in second order (c^2 / gap: ~1e-18 relative at 1e-9). Negative: one block per
  // group.
  double decoupleThreshold = 1e-9;
};

// What the ROM is built from: the FE model at unit loads (fluid density 1 kg/m3: its added mass
// is the added mass per kg/m3) and the distributed lateral support.
struct ModalRomParameters {
  structure::StructureModel unitModel;
  double supportStiffness_N_m2 = 0;
  double supportAngle_deg = 0;
};

class ModalRom {
 public:
  ModalRom() = default;
  // `p.unitModel` has the mesh of options.elements elements.
  ModalRom(const ModalRomParameters& p, const ModalRomOptions& options);

  // Wet eigenvalues omega^2 (rad^2/s^2, ascending, buckled ones negative) of all groups,
  // with the kind of each; `out` must hold basisSize() entries. Returns the count.
  int eigenvalues(double density_kg_m3, double effectiveTension_N, double* lambda, int* kind) const;
  // Natural frequencies of the first `count` unbuckled modes (omega^2 > 0), ascending.
  int naturalModes(double density_kg_m3, double effectiveTension_N, int count, NaturalMode* out,
                   int capacity) const;
  std::vector<NaturalMode> naturalModes(double density_kg_m3, double effectiveTension_N,
                                        int count) const;

  int basisSize() const { return basisSize_; }
  bool empty() const { return groups_.empty(); }
  const ModalRomOptions& options() const { return options_; }

 private:
  struct Group {
    int kind = 0;               // 0 lateral, 1 torsional, 2 axial
    Eigen::VectorXd dryEigen;   // Lambda (rad^2/s^2)
    Eigen::MatrixXd addedMass;  // Phi^T Ma1 Phi (per kg/m3)
    Eigen::MatrixXd geometric;  // Phi^T Kg1 Phi (per N of tension)
    // Query form (per block, below): in the eigenbasis V of addedMass (= V D V^T) the reduced
    // mass is the diagonal I + rho D, so omega^2 are the eigenvalues of S (K0 + T G) S with
    // S = (I + rho D)^-1/2, K0 = V^T Lambda V, G = V^T geometric V: one small symmetric
    // eigenproblem, no factorisation.
    bool loadDependent = false;
    int sameAs = -1;  // identical to an earlier group: reuse its eigenvalues
    // Blocks of basis modes that the projections couple (ModalRomOptions::decoupleThreshold):
    // a 1x1 block is omega^2 = (Lambda_i + T G_ii) / (1 + rho Ma_ii); a larger one is solved in
    // the query form above, restricted to its modes.
    struct Block {
      std::vector<int> modes;            // basis modes of the group in this block, ascending
      Eigen::VectorXd massEigen;         // D
      Eigen::MatrixXd stiffnessRotated;  // K0
      Eigen::MatrixXd geometricRotated;  // G
    };
    std::vector<Block> blocks;
    Eigen::VectorXd diagStiffness, diagAddedMass,
        diagGeometric;  // of the 1x1 blocks, by mode (else unused)
  };
  static std::vector<Group::Block> coupledBlocks(const Group& grp, double threshold);
  bool reuseSolvedGroup(std::vector<std::array<Eigen::MatrixXd, 4>>& solvedBlocks,
                        const std::array<Eigen::MatrixXd, 4>& blocks, int kind);
  void addDryBasisGroup(const std::array<Eigen::MatrixXd, 4>& blocks, int kind);
  int unsortedEigenvalues(double density_kg_m3, double effectiveTension_N, double* lambda,
                          int* kind) const;
  std::vector<Group> groups_;
  ModalRomOptions options_;
  int basisSize_ = 0;
};

}  // namespace annulus::rom
