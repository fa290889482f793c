// `mpirun -np 2 annulus simulate` shares the coupled solver's fluid strips over two MPI ranks and
// gives the serial run's results: each rank steps its own strips, the per-strip loads are summed
// with exact -0.0 fillers, and the structure is solved identically on both (strip_comm.hpp). So
// the comparison is exact (bitwise), not within a tolerance.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_helpers.hpp"

namespace fs = std::filesystem;

#ifdef ANNULUS_WITH_MPI
namespace {
std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Wall-clock figures (every key ending in wall_time_s) and the rank count are the only keys that
// may differ.
const std::set<std::string> kExcludedNames = {"mpi_ranks"};
bool excluded(const std::string& key) {
  const std::string clock = "wall_time_s";
  return kExcludedNames.count(key) ||
         (key.size() >= clock.size() &&
          key.compare(key.size() - clock.size(), clock.size(), clock) == 0);
}

struct Comparison {
  int numbers = 0, others = 0;
  double maxAbsDiff = 0.0;
  std::vector<std::string> mismatches;
};

void compare(const nlohmann::json& a, const nlohmann::json& b, const std::string& path,
             Comparison& c) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (excluded(it.key())) continue;
      if (!b.contains(it.key())) {
        c.mismatches.push_back(path + "/" + it.key() + ": missing in the MPI run");
        continue;
      }
      compare(it.value(), b[it.key()], path + "/" + it.key(), c);
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!excluded(it.key()) && !a.contains(it.key()))
        c.mismatches.push_back(path + "/" + it.key() + ": missing in the serial run");
  } else if (a.is_array() && b.is_array()) {
    if (a.size() != b.size()) {
      c.mismatches.push_back(path + ": array sizes differ");
      return;
    }
    for (std::size_t i = 0; i < a.size(); ++i)
      compare(a[i], b[i], path + "/" + std::to_string(i), c);
  } else if (a.is_number() && b.is_number()) {
    ++c.numbers;
    const double x = a.get<double>(), y = b.get<double>();
    if (!(x == y) && !(std::isnan(x) && std::isnan(y))) {
      c.maxAbsDiff = std::max(c.maxAbsDiff, std::abs(x - y));
      c.mismatches.push_back(path + ": serial " + a.dump() + " vs MPI " + b.dump());
    }
  } else {
    ++c.others;
    if (a != b) c.mismatches.push_back(path + ": serial " + a.dump() + " vs MPI " + b.dump());
  }
}

int run(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}
}  // namespace
#endif

TEST(MpiStrips, SerialAndTwoRanksGiveIdenticalSummaryAndTimeseries) {
#ifndef ANNULUS_WITH_MPI
  GTEST_SKIP() << "built without MPI (ANNULUS_WITH_MPI off or MPI not found at configure time)";
#else
  const std::string mpiexec = ANNULUS_MPIEXEC;
  if (mpiexec.empty() || access(mpiexec.c_str(), X_OK) != 0)
    GTEST_SKIP() << "no MPI launcher at '" << mpiexec << "' (install openmpi-bin)";
  const fs::path dir = fs::path(testing::TempDir()) / "annulus-mpi-strips";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The short vertical two-way run of coupling_cli_test with 2 strips: one per rank, and the mid
  // strip (the profile's) is rank 1's, so the profile goes through the reduction too.
  const std::string y = annulus::test::shortVerticalWetScenario(ANNULUS_SOURCE_DIR);
  std::ofstream(dir / "wet.yaml") << y;
  // One thread per process in both runs: the comparison is about the ranks, not OpenMP.
  const std::string env = "OMP_NUM_THREADS=1 ";
  const std::string args = " simulate " + (dir / "wet.yaml").string() + " --vtk --out ";
  const std::string serial = env + ANNULUS_CLI + args + (dir / "serial").string() + " > " +
                             (dir / "serial.stdout").string() + " 2> " +
                             (dir / "serial.stderr").string();
  ASSERT_EQ(run(serial), 0) << readFile(dir / "serial.stderr");
  const std::string mpi = env + mpiexec +
                          " --allow-run-as-root --oversubscribe --bind-to none -np 2 " +
                          ANNULUS_CLI + args + (dir / "mpi").string() + " > " +
                          (dir / "mpi.stdout").string() + " 2> " + (dir / "mpi.stderr").string();
  ASSERT_EQ(run(mpi), 0) << readFile(dir / "mpi.stderr");

  const nlohmann::json a = nlohmann::json::parse(readFile(dir / "serial/summary.json"));
  const nlohmann::json b = nlohmann::json::parse(readFile(dir / "mpi/summary.json"));
  EXPECT_EQ(a["solver"]["mpi_ranks"], 1);
  EXPECT_EQ(b["solver"]["mpi_ranks"], 2);
  ASSERT_EQ(b["coupling"]["strips"].size(), 2u);
  EXPECT_GT(b["coupling"]["fluid_steps"].get<long long>(), 0);
  Comparison c;
  compare(a, b, "", c);
  std::printf(
      "serial vs 2 MPI ranks: %d numeric and %d other summary.json values compared (excluded: "
      "*wall_time_s, mpi_ranks), %zu differ, max |diff| %g\n",
      c.numbers, c.others, c.mismatches.size(), c.maxAbsDiff);
  EXPECT_GT(c.numbers, 50);
  for (const auto& m : c.mismatches) ADD_FAILURE() << m;

  // The files: byte for byte (rank 0 wrote the CSVs; the VTU of strip 1 is rank 1's).
  for (const char* f : {"timeseries.csv", "contact_profile.csv", "strip_profile_mid.csv",
                        "strip00_000001.vtu", "strip01_000001.vtu", "strip01_000002.vtu"}) {
    ASSERT_TRUE(fs::exists(dir / "serial" / f)) << f;
    ASSERT_TRUE(fs::exists(dir / "mpi" / f)) << f;
    const std::string sa = readFile(dir / "serial" / f), sb = readFile(dir / "mpi" / f);
    EXPECT_GT(sa.size(), 100u) << f;
    EXPECT_TRUE(sa == sb) << f << " differs between the serial and the MPI run";
    std::printf("%s: %zu bytes, %s\n", f, sa.size(), sa == sb ? "identical" : "DIFFERENT");
  }
  // Only rank 0 printed the result line and the progress.
  const std::string out = readFile(dir / "mpi.stdout");
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_NE(readFile(dir / "mpi.stderr").find("2 MPI ranks share 2 fluid strips"),
            std::string::npos)
      << readFile(dir / "mpi.stderr");
#endif
}

// `mpirun -np 2 annulus run-backend --backend coupled:fine` (what a calibration run on 2 Slurm
// tasks runs under srun): the ranks share the 2 strips and give the serial run's figures exactly.
TEST(MpiStrips, RunBackendOnTwoRanksGivesTheSerialFigures) {
#ifndef ANNULUS_WITH_MPI
  GTEST_SKIP() << "built without MPI";
#else
  const std::string mpiexec = ANNULUS_MPIEXEC;
  if (mpiexec.empty() || access(mpiexec.c_str(), X_OK) != 0)
    GTEST_SKIP() << "no MPI launcher at '" << mpiexec << "' (install openmpi-bin)";
  const fs::path dir = fs::path(testing::TempDir()) / "annulus-mpi-run-backend";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "wet.yaml") << annulus::test::shortVerticalWetScenario(ANNULUS_SOURCE_DIR);
  const std::string args =
      std::string(" run-backend --backend coupled:fine ") + (dir / "wet.yaml").string() + " --out ";
  int rc = 0;
  const std::string serial = annulus::test::runShell(
      "OMP_NUM_THREADS=1 " + std::string(ANNULUS_CLI) + args + (dir / "serial.json").string(), &rc);
  ASSERT_EQ(rc, 0) << serial;
  const std::string mpi =
      annulus::test::runShell("OMP_NUM_THREADS=1 " + mpiexec +
                                  " --allow-run-as-root --oversubscribe --bind-to none -np 2 " +
                                  ANNULUS_CLI + args + (dir / "mpi.json").string(),
                              &rc);
  ASSERT_EQ(rc, 0) << mpi;
  EXPECT_NE(mpi.find("2 MPI ranks share 2 fluid strips"), std::string::npos) << mpi;
  nlohmann::json a = nlohmann::json::parse(readFile(dir / "serial.json"));
  nlohmann::json b = nlohmann::json::parse(readFile(dir / "mpi.json"));
  EXPECT_EQ(a["mpi_ranks"], 1);
  EXPECT_EQ(b["mpi_ranks"], 2);
  for (auto* j : {&a, &b}) {
    j->erase("mpi_ranks");
    j->erase("wall_time_s");
  }
  EXPECT_EQ(a.size(), 7u) << a.dump();
  EXPECT_NE(a["drive_torque_Nm"].get<double>(), 0.0);
  EXPECT_EQ(a.dump(), b.dump());
#endif
}
