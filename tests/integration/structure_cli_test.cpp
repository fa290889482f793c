// `annulus simulate` and `annulus modal` end to end (docs/interfaces.md command line and
// summary.json).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("annulus_structure_cli_" + std::to_string(::getpid())) / name;
  fs::create_directories(p);
  return p;
}

std::string readFile(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

int runCli(const std::string& args, const fs::path& stdoutFile) {
  const std::string cmd = std::string(ANNULUS_CLI) + " " + args + " > " + stdoutFile.string() +
                          " 2> " + stdoutFile.string() + ".err";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// A short version of the study's benchmark (40 elements, 0.12 s), with or without the fluid block.
std::string shortScenario(bool withFluid) {
  std::string s = readFile(fs::path(ANNULUS_SOURCE_DIR) / "models/scenarios/paper-benchmark.yaml");
  auto replace = [&s](const std::string& a, const std::string& b) {
    const auto at = s.find(a);
    ASSERT_NE(at, std::string::npos) << a;
    s.replace(at, a.size(), b);
  };
  replace("elements: 200", "elements: 40");
  replace("end_time_s: 3.0", "end_time_s: 0.12");
  if (!withFluid) {
    const auto a = s.find("fluid:"), b = s.find("operation:");
    s.erase(a, b - a);
  }
  return s;
}

TEST(StructureCli, SimulateDryWritesSummaryTimeseriesAndPlots) {
  const fs::path dir = scratch("dry");
  std::ofstream(dir / "dry.yaml") << shortScenario(false);
  ASSERT_EQ(runCli("simulate " + (dir / "dry.yaml").string() + " --out " + (dir / "out").string(),
                   dir / "stdout"),
            0)
      << readFile(dir / "stdout.err");
  const nlohmann::json j = nlohmann::json::parse(readFile(dir / "out/summary.json"));
  for (const char* k : {"friction_torque_Nm", "drive_torque_Nm", "deviation_angle_deg",
                        "contact_force_N", "lateral_displacement_m", "kinetic_energy_J"})
    for (const char* stat : {"mean", "std", "min", "max"})
      EXPECT_TRUE(j[k][stat].is_number()) << k << "." << stat;
  for (const char* k : {"sfed_J_per_m", "tree_J", "tree_J_per_m"})
    EXPECT_TRUE(j[k].is_number()) << k;
  EXPECT_GT(j["natural_frequencies_Hz"]["dry"].size(), 0u);
  EXPECT_TRUE(j["natural_frequencies_Hz"]["wet"].empty());
  EXPECT_EQ(j["solver"]["fluid_model"], "none (dry)");
  EXPECT_GT(j["solver"]["steps"].get<long long>(), 0);
  EXPECT_TRUE(j.contains("regime") && j.contains("coupling") && j.contains("scenario"));
  // Friction torque of the dry string is of the soft-string size (docs/physics.md sec. 7: 15-19 N
  // m).
  EXPECT_GT(j["friction_torque_Nm"]["mean"].get<double>(), 10.0);
  EXPECT_LT(j["friction_torque_Nm"]["mean"].get<double>(), 20.0);
  // Energy balance over the averaging window: the works close on the stored energy (2%), and the
  // wall friction's work is the friction torque times the spin (SFED * L, rectangle rule: 5%).
  const nlohmann::json& e = j["energy_balance"];
  ASSERT_TRUE(e.is_object());
  EXPECT_GT(e["drive_work_J"].get<double>(), 0.0);
  EXPECT_LT(std::abs(e["residual_fraction_of_drive_work"].get<double>()), 0.02);
  const double sfedWork_J =
      j["sfed_J_per_m"].get<double>() * j["scenario"]["string"]["length_m"].get<double>();
  EXPECT_NEAR(-e["wall_friction_work_J"].get<double>(), sfedWork_J, 0.05 * sfedWork_J);
  const std::string csv = readFile(dir / "out/timeseries.csv");
  EXPECT_EQ(csv.rfind("time_s,", 0), 0u);
  EXPECT_GE(std::count(csv.begin(), csv.end(), '\n'), 13);
  for (const char* f : {"torques.svg", "orbit.svg", "contact_force.svg", "contact_profile.csv"})
    EXPECT_TRUE(fs::file_size(dir / "out" / f) > 100) << f;
  EXPECT_NE(readFile(dir / "stdout.err").find("ETA"), std::string::npos)
      << "progress with ETA on stderr";
}

TEST(StructureCli, SimulateWithFluidStatesAddedMassAndBuoyancyOnly) {
  const fs::path dir = scratch("wet");
  std::ofstream(dir / "wet.yaml") << shortScenario(true);
  ASSERT_EQ(runCli("simulate " + (dir / "wet.yaml").string() + " --fluid-model added-mass --out " +
                       (dir / "out").string(),
                   dir / "stdout"),
            0)
      << readFile(dir / "stdout.err");
  const nlohmann::json j = nlohmann::json::parse(readFile(dir / "out/summary.json"));
  EXPECT_EQ(j["solver"]["fluid_model"], "added-mass+buoyancy only");
  EXPECT_GT(j["natural_frequencies_Hz"]["wet"].size(), 0u);
  EXPECT_NE(readFile(dir / "stdout.err").find("added mass only"), std::string::npos);
}

TEST(StructureCli, SimulateWithoutOutIsBadInput) {
  const fs::path dir = scratch("noout");
  EXPECT_EQ(
      runCli("simulate " +
                 (fs::path(ANNULUS_SOURCE_DIR) / "models/scenarios/paper-benchmark.yaml").string(),
             dir / "stdout"),
      2);
}

TEST(StructureCli, ModalJsonDryAndWetWithCampbellDiagram) {
  const fs::path dir = scratch("modal");
  // No feed force and no pump pressure: the wet problem differs from the dry one by the added
  // mass alone, so mode i wet is below mode i dry (a compressed string would reorder buckled
  // modes).
  std::string yaml = shortScenario(true);
  yaml.replace(yaml.find("feed_force_N: 10000"), 19, "feed_force_N: 0");
  yaml.replace(yaml.find("pump_pressure_Pa: 0.5e6"), 23, "pump_pressure_Pa: 0");
  std::ofstream(dir / "modal.yaml") << yaml;
  ASSERT_EQ(
      runCli("modal " + (dir / "modal.yaml").string() + " --json --out " + (dir / "out").string(),
             dir / "stdout"),
      0)
      << readFile(dir / "stdout.err");
  const nlohmann::json j = nlohmann::json::parse(readFile(dir / "stdout"));
  ASSERT_GE(j["modes"].size(), 4u);
  for (const auto& m : j["modes"]) {
    EXPECT_TRUE(m["dry_Hz"].is_number());
    EXPECT_TRUE(m["wet_Hz"].is_number());
    EXPECT_TRUE(m["dry_kind"] == "lateral" || m["dry_kind"] == "torsional" ||
                m["dry_kind"] == "axial");
  }
  // Added mass lowers every lateral frequency with a positive dry value.
  for (const auto& m : j["modes"]) {
    if (m["dry_kind"] == "lateral" && m["dry_Hz"].get<double>() > 0) {
      EXPECT_LT(m["wet_Hz"].get<double>(), m["dry_Hz"].get<double>());
    }
  }
  EXPECT_GT(fs::file_size(dir / "out/campbell.svg"), 500u);
}

}  // namespace

// Sweeps from the command line: --set changes an operating-point input (validated like the
// file), --dry drops the fluid block; a bad key or value is exit 2 naming it.
TEST(StructureCli, SimulateSetAndDryOverrideTheScenarioAndAreValidated) {
  const fs::path dir = scratch("set-dry");
  std::ofstream(dir / "wet.yaml") << shortScenario(true);
  ASSERT_EQ(runCli("simulate " + (dir / "wet.yaml").string() +
                       " --fluid-model added-mass --set rotary_speed_rpm=750 "
                       "--set density_kg_m3=1300 --out " +
                       (dir / "a").string(),
                   dir / "a.txt"),
            0)
      << readFile(dir / "a.txt.err");
  const auto a = nlohmann::json::parse(readFile(dir / "a/summary.json"));
  EXPECT_DOUBLE_EQ(a["scenario"]["operation"]["rotary_speed_rpm"].get<double>(), 750.0);
  EXPECT_DOUBLE_EQ(a["scenario"]["fluid"]["density_kg_m3"].get<double>(), 1300.0);
  // The record still says which values were the file's defaults (the override re-reads the
  // scenario with every field spelled out); an overridden key is not among them.
  std::ofstream(dir / "plain.yaml") << shortScenario(true);
  ASSERT_EQ(runCli("simulate " + (dir / "plain.yaml").string() +
                       " --fluid-model added-mass --out " + (dir / "p").string(),
                   dir / "p.txt"),
            0);
  const auto p = nlohmann::json::parse(readFile(dir / "p/summary.json"));
  ASSERT_FALSE(p["scenario"]["applied_defaults"].empty());
  EXPECT_EQ(a["scenario"]["applied_defaults"], p["scenario"]["applied_defaults"])
      << a["scenario"]["applied_defaults"].dump();
  ASSERT_EQ(
      runCli("simulate " + (dir / "wet.yaml").string() + " --dry --out " + (dir / "b").string(),
             dir / "b.txt"),
      0)
      << readFile(dir / "b.txt.err");
  const auto b = nlohmann::json::parse(readFile(dir / "b/summary.json"));
  EXPECT_FALSE(b["scenario"].contains("fluid"));
  EXPECT_EQ(b["solver"]["fluid_model"], "none (dry)");
  EXPECT_NE(a["scenario_hash"], b["scenario_hash"]);

  EXPECT_EQ(runCli("simulate " + (dir / "wet.yaml").string() + " --set rotary_sped_rpm=5 --out " +
                       (dir / "c").string(),
                   dir / "c.txt"),
            2);
  EXPECT_NE(readFile(dir / "c.txt.err").find("did you mean 'rotary_speed_rpm'"), std::string::npos)
      << readFile(dir / "c.txt.err");
  EXPECT_EQ(runCli("simulate " + (dir / "wet.yaml").string() + " --set density_kg_m3=-5 --out " +
                       (dir / "d").string(),
                   dir / "d.txt"),
            2);
  EXPECT_NE(readFile(dir / "d.txt.err").find("density_kg_m3"), std::string::npos)
      << readFile(dir / "d.txt.err");
  EXPECT_EQ(runCli("simulate " + (dir / "wet.yaml").string() +
                       " --dry --set flow_rate_L_min=50 --out " + (dir / "e").string(),
                   dir / "e.txt"),
            2);
  EXPECT_NE(readFile(dir / "e.txt.err").find("no fluid block"), std::string::npos)
      << readFile(dir / "e.txt.err");
}
