// Unit checks of the structure module's building blocks and of the plot/CSV writers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "annulus/geometry/derived.hpp"
#include "annulus/io/csv.hpp"
#include "annulus/io/svg_plot.hpp"
#include "annulus/structure/assembly.hpp"
#include "annulus/structure/solver.hpp"

namespace annulus::structure {
namespace {

BeamSection steelPipe() {
  BeamSection b;
  b.bendingStiffness_Nm2 = 1.164e5;
  b.torsionalStiffness_Nm2 = 1.8e5;
  b.axialStiffness_N = 3.6e8;
  b.massPerLength_kg_m = 8.14;
  b.polarInertiaPerLength_kg_m = 8.9e-3;
  b.length_m = 0.5;
  return b;
}

TEST(StructureUnit, ElementMatricesSymmetricAndRigidMotionsCostNoStrainEnergy) {
  const BeamSection b = steelPipe();
  const Matrix12 k = elementStiffness(b), m = elementMass(b);
  EXPECT_LT((k - k.transpose()).norm(), 1e-9 * k.norm());
  EXPECT_LT((m - m.transpose()).norm(), 1e-12 * m.norm());
  // Rigid translation in x, rigid spin, rigid axial shift and a rigid rotation in the x-z plane.
  Eigen::Matrix<double, 12, 1> tx = Eigen::Matrix<double, 12, 1>::Zero(), spin = tx, axial = tx,
                               rot = tx;
  tx(kX) = tx(6 + kX) = 1;
  spin(kPhi) = spin(6 + kPhi) = 1;
  axial(kZ) = axial(6 + kZ) = 1;
  rot(kSlopeX) = rot(6 + kSlopeX) = 1e-3;
  rot(6 + kX) = 1e-3 * b.length_m;
  for (const auto& u : {tx, spin, axial, rot}) EXPECT_LT((k * u).norm(), 1e-9 * k.norm());
  // Total translational mass of the consistent matrix is m l.
  EXPECT_NEAR(tx.dot(m * tx), b.massPerLength_kg_m * b.length_m, 1e-12);
  const auto lumped = elementLumpedMass(b);
  EXPECT_NEAR(lumped(kX) + lumped(6 + kX), b.massPerLength_kg_m * b.length_m, 1e-12);
}

TEST(StructureUnit, TorqueDrivenFreeShaftSpinsUpAtTorqueOverInertia) {
  BeamSection b = steelPipe();
  StructureModel m = makeUniformChain(10, 5.0, b);
  for (int i = 0; i < m.nodes; ++i)
    for (int d : {int(kX), int(kY), int(kZ), int(kSlopeX), int(kSlopeY)})
      m.constraints.push_back({i, d, DofConstraint::Kind::Fixed, 0.0});
  m.drive.mode = DriveMode::PrescribedTorque;
  m.drive.torque_Nm = 2.0;
  StructureSolver s(m, SolverOptions{});
  for (int k = 0; k < 100; ++k) s.advance(1e-3);
  // Mean spin rate over the shaft = T t / (rho J L) (torsional waves average out over nodes).
  double mean = 0;
  for (int i = 0; i < m.nodes; ++i) mean += s.spinRate_rad_s(i) * m.nodeTributaryLength_m(i);
  mean /= 5.0;
  const double exact = 2.0 * 0.1 / (b.polarInertiaPerLength_kg_m * 5.0);
  EXPECT_NEAR(mean, exact, 1e-6 * exact);
  EXPECT_DOUBLE_EQ(s.driveTorque_Nm(), 2.0);
}

TEST(StructureUnit, GeometricStiffnessIsLinearInTension) {
  BeamSection b = steelPipe();
  b.axialForce_N = -750.0;
  const StructureModel m = makeUniformChain(6, 3.0, b);
  const SparseMatrix unit = assembleGeometricStiffnessPerUnitTension(m);
  const SparseMatrix kg = assembleStructuralMatrices(m).geometricStiffness_N_m;
  EXPECT_LT(SparseMatrix(kg - (-750.0) * unit).norm(), 1e-12 * kg.norm());
}

TEST(StructureUnit, DeviationAngleIsPositiveToTheRightLookingDownhole) {
  // x points left looking downhole (model.hpp), so a centre at -x (right) and low gives > 0.
  EXPECT_NEAR(deviationAngle_rad(0.0, -1.0), 0.0, 1e-15);
  EXPECT_NEAR(deviationAngle_rad(-1.0, -1.0), kPi / 4, 1e-15);
  EXPECT_NEAR(deviationAngle_rad(1.0, -1.0), -kPi / 4, 1e-15);
}

TEST(IoUnit, SvgPlotHasEverySeriesAndLabel) {
  io::SvgPlot p("Torques & more", "time (s)", "torque (N m)");
  p.addLine("drive", {0, 1, 2}, {0, 1, 4}).addScatter("samples <raw>", {0.5, 1.5}, {1, 2});
  const std::string svg = p.render();
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("Torques &amp; more"), std::string::npos);
  EXPECT_NE(svg.find("drive"), std::string::npos);
  EXPECT_NE(svg.find("samples &lt;raw&gt;"), std::string::npos);
  EXPECT_NE(svg.find("<polyline"), std::string::npos);
  EXPECT_NE(svg.find("<circle"), std::string::npos);
  EXPECT_NE(svg.find("time (s)"), std::string::npos);
}

TEST(IoUnit, CsvWriterRoundTripsNumbersAndQuotesHeaders) {
  const auto path = std::filesystem::temp_directory_path() / "annulus_structure_csv_test.csv";
  {
    io::CsvWriter w(path.string(), {"t_s", "a,b"});
    w.row({0.1, 1.0 / 3.0});
    EXPECT_THROW(w.row({1.0}), std::logic_error);
  }
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), "t_s,\"a,b\"\n0.1,0.3333333333333333\n");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace annulus::structure
