// The `annulus validate` command as a user runs it: exit codes and messages (docs/interfaces.md).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {
struct Result {
  int exitCode;
  std::string output;  // stdout + stderr
};

Result runCli(const std::string& args) {
  const std::string cmd = std::string(ANNULUS_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = std::string(testing::TempDir()) + "/" + name;
  std::ofstream(path) << text;
  return path;
}
const std::string kBenchmark = ANNULUS_SOURCE_DIR "/models/scenarios/paper-benchmark.yaml";
}  // namespace

TEST(CliValidate, BenchmarkShowsDerivedValues) {
  const Result r = runCli("validate " + kBenchmark);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("equivalent contact radius R0"), std::string::npos);
  EXPECT_NE(r.output.find("539.6 mm"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Taylor vortices expected"), std::string::npos);
}

TEST(CliValidate, JsonOutputParses) {
  const Result r = runCli("validate " + kBenchmark + " --json 2>/dev/null");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_NEAR(j["derived"]["equivalent_contact_radius_R0_m"].get<double>(), 0.5396, 5e-5);
  EXPECT_EQ(j["scenario"]["name"], "paper-benchmark");
}

TEST(CliValidate, BadScenarioExitsTwoNamingEachKey) {
  const std::string bad = writeTemp("bad.yaml", R"(name: bad
well:
  hole_diameter_m: 0.076
  formation: {youngs_modulus_Pa: 52.0e9, poisson_ratio: 0.26}
string:
  length_m: 20.0
  outer_diamter_m: 0.071
  inner_diameter_m: -0.061
  material: {youngs_modulus_Pa: 205.0e9, poisson_ratio: 0.29, density_kg_m3: 7850}
  elements: twenty
operation: {rotary_speed_rpm: 600, feed_force_N: 10000}
contact: {friction_coefficient: 0.3621}
simulation: {end_time_s: 3.0, output_interval_s: 0.01}
)");
  const Result r = runCli("validate " + bad);
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("string.outer_diamter_m: unknown key; did you mean 'outer_diameter_m'?"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("string.inner_diameter_m: value -0.061 is out of range"),
            std::string::npos);
  EXPECT_NE(r.output.find("string.elements: expected an integer"), std::string::npos);
}

TEST(CliValidate, MissingFileAndUnknownFlag) {
  EXPECT_EQ(runCli("validate /nonexistent.yaml").exitCode, 2);
  EXPECT_EQ(runCli("validate " + kBenchmark + " --jsn").exitCode, 2);
  EXPECT_EQ(runCli("frobnicate").exitCode, 2);
  EXPECT_EQ(runCli("validate --help").exitCode, 0);
}
