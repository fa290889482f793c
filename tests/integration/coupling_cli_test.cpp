// `annulus simulate` with a fluid block runs the two-way coupled solver end to end (coarse).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_helpers.hpp"

namespace fs = std::filesystem;

namespace {
std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
void replace(std::string& s, const std::string& a, const std::string& b) {
  const auto at = s.find(a);
  ASSERT_NE(at, std::string::npos) << a;
  s.replace(at, a.size(), b);
}
}  // namespace

TEST(CouplingCli, SimulateTwoWayWritesCouplingStatsStripPlotsAndVtu) {
  const fs::path dir = fs::path(testing::TempDir()) / "annulus-coupling-cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Vertical: the pipe stays near the axis, so the short run exercises the whole two-way path
  // without the pipe dropping onto the wall through a concentric fluid start (which is slow).
  const std::string y = annulus::test::shortVerticalWetScenario(ANNULUS_SOURCE_DIR);
  std::ofstream(dir / "wet.yaml") << y;
  const std::string cmd = std::string(ANNULUS_CLI) + " simulate " + (dir / "wet.yaml").string() +
                          " --vtk --out " + (dir / "out").string() + " > " +
                          (dir / "stdout").string() + " 2> " + (dir / "stderr").string();
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << readFile(dir / "stderr");
  const nlohmann::json j = nlohmann::json::parse(readFile(dir / "out/summary.json"));
  EXPECT_EQ(j["solver"]["fluid_model"], "two-way MPS strips");
  EXPECT_GT(j["solver"]["particles"].get<int>(), 4000);
  EXPECT_GT(j["coupling"]["steps"].get<long long>(), 0);
  EXPECT_GE(j["coupling"]["iterations"].get<long long>(), j["coupling"]["steps"].get<long long>());
  EXPECT_EQ(j["coupling"]["strips"].size(), 2u);
  EXPECT_TRUE(j["regime"]["sommerfeld_number"].is_number());
  EXPECT_TRUE(j["regime"]["sommerfeld_number"].get<double>() >= 0.0);
  for (const char* f : {"torques.svg", "orbit.svg", "deviation_angle.svg", "strip_velocity_mid.svg",
                        "strip_pressure_mid.svg", "strip_profile_mid.csv", "strip00_000001.vtu"})
    EXPECT_TRUE(fs::exists(dir / "out" / f) && fs::file_size(dir / "out" / f) > 100) << f;
  EXPECT_NE(readFile(dir / "stderr").find("ETA"), std::string::npos);
  // The fluid side of the energy balance: with 50 L/min the pump's axial pressure gradient does
  // work on the strips' fluid, and the residual is what the other four terms leave.
  const auto& fs = j["energy_balance"]["fluid_side"];
  EXPECT_GT(fs["pump_work_J"].get<double>(), 0.0);
  EXPECT_NEAR(fs["residual_J"].get<double>(),
              fs["work_from_string_J"].get<double>() + fs["pump_work_J"].get<double>() -
                  fs["fluid_kinetic_energy_change_J"].get<double>() -
                  fs["viscous_dissipation_J"].get<double>(),
              1e-12);
  EXPECT_DOUBLE_EQ(fs["work_from_string_J"].get<double>(),
                   -j["energy_balance"]["fluid_work_J"].get<double>());
}

// The study's horizontal benchmark: the pipe settles onto the low side before the fluid starts,
// and each strip's inner wall is moved there gradually (CoupledSolver::settleStatic). A jump of
// the wall through the particles (or a wall speed tied to the CFL step) blew the strips up
// ("particles left the domain"); now the run goes on with finite figures, the strips sit at the
// clamped eccentricity and the fluid keeps a sane time step (few substeps per coupling step).
TEST(CouplingCli, HorizontalSettledPipeStartsTheStripsEccentricWithoutBlowUp) {
  const fs::path dir = fs::path(testing::TempDir()) / "annulus-coupling-horizontal";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string y = readFile(fs::path(ANNULUS_SOURCE_DIR) / "models/scenarios/paper-benchmark.yaml");
  replace(y, "end_time_s: 3.0", "end_time_s: 0.001");
  replace(y, "output_interval_s: 0.01", "output_interval_s: 0.0005");
  std::ofstream(dir / "horizontal.yaml") << y;
  const std::string cmd = std::string(ANNULUS_CLI) + " simulate " +
                          (dir / "horizontal.yaml").string() + " --fidelity calibration --out " +
                          (dir / "out").string() + " > " + (dir / "stdout").string() + " 2> " +
                          (dir / "stderr").string();
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << readFile(dir / "stderr");
  const nlohmann::json j = nlohmann::json::parse(readFile(dir / "out/summary.json"));
  ASSERT_EQ(j["coupling"]["strips"].size(), 1u);  // the calibration preset's one strip
  for (const auto& s : j["coupling"]["strips"]) {
    EXPECT_GT(s["eccentricity"].get<double>(), 0.4) << s.dump();  // lying on the low side, clamped
    EXPECT_TRUE(s["offset_clamped"].get<bool>());
  }
  EXPECT_EQ(j["coupling"]["unconverged_steps"].get<long long>(), 0);
  const double perStep = j["coupling"]["fluid_steps"].get<double>() /
                         j["coupling"]["iterations"].get<double>() /
                         static_cast<double>(j["coupling"]["strips"].size());
  EXPECT_LT(perStep, 5.0) << "fluid substeps per strip and interface iteration";
  // Every fluid step's PPE is counted once: by the reused factor (with its CG iterations) or not.
  const nlohmann::json& ppe = j["coupling"]["ppe"];
  EXPECT_EQ(ppe["solves_by_reused_factor"].get<long long>() + ppe["other_solves"].get<long long>(),
            j["coupling"]["fluid_steps"].get<long long>())
      << ppe.dump();
  EXPECT_GT(ppe["solves_by_reused_factor"].get<long long>(), 0) << ppe.dump();
  EXPECT_GE(ppe["mean_cg_iterations_by_reused_factor"].get<double>(), 1.0);
  EXPECT_LE(ppe["mean_cg_iterations_by_reused_factor"].get<double>(), 16.0);
  for (const char* k :
       {"friction_torque_Nm", "drive_torque_Nm", "deviation_angle_deg", "contact_force_N"})
    EXPECT_TRUE(std::isfinite(j[k]["mean"].get<double>())) << k;
}

// The coupling flags are checked before anything runs: the error names the flag, its value and
// the allowed range (or that it is not a number), and the exit status is non-zero.
TEST(CouplingCli, BadCouplingFlagsNameTheFlagItsValueAndTheRange) {
  const fs::path dir = fs::path(testing::TempDir()) / "annulus-coupling-cli-flags";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "wet.yaml") << annulus::test::shortVerticalWetScenario(ANNULUS_SOURCE_DIR);
  struct Case {
    std::string flags, expect1, expect2;
  };
  const std::vector<Case> cases = {
      {"--coupling-step -1e-4", "--coupling-step", "[1e-06, 0.005]"},
      {"--coupling-step 0.5", "value 0.5", "[1e-06, 0.005]"},
      {"--coupling-step 1e-4x", "--coupling-step", "not a number"},
      {"--coupling-tolerance 2", "--coupling-tolerance", "[1e-08, 0.5]"},
      {"--coupling-tolerance nan", "--coupling-tolerance", "not a number"},
  };
  for (const Case& c : cases) {
    const std::string cmd = std::string(ANNULUS_CLI) + " simulate " + (dir / "wet.yaml").string() +
                            " --out " + (dir / "out").string() + " " + c.flags +
                            " > /dev/null 2> " + (dir / "stderr").string();
    const int st = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(st)) << c.flags;
    EXPECT_NE(WEXITSTATUS(st), 0) << c.flags;
    const std::string err = readFile(dir / "stderr");
    EXPECT_NE(err.find(c.expect1), std::string::npos) << c.flags << ": " << err;
    EXPECT_NE(err.find(c.expect2), std::string::npos) << c.flags << ": " << err;
    EXPECT_FALSE(fs::exists(dir / "out" / "summary.json")) << c.flags;
  }
}
