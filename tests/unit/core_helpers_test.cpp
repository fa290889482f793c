// The engine's shared helpers: did-you-mean, atomic file writes, child processes, and the
// fidelity and fluid-model names.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "annulus/core/did_you_mean.hpp"
#include "annulus/core/error.hpp"
#include "annulus/core/process.hpp"
#include "annulus/coupling/fidelity.hpp"
#include "annulus/io/atomic_file.hpp"
#include "support/test_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using namespace annulus;

TEST(CoreDidYouMean, EditDistanceIsLevenshtein) {
  EXPECT_EQ(editDistance("", ""), 0u);
  EXPECT_EQ(editDistance("abc", ""), 3u);
  EXPECT_EQ(editDistance("", "abc"), 3u);
  EXPECT_EQ(editDistance("kitten", "sitting"), 3u);  // the textbook case: 2 substitutions, 1 insert
  EXPECT_EQ(editDistance("flaw", "lawn"), 2u);
  EXPECT_EQ(editDistance("values", "values"), 0u);
}

TEST(CoreDidYouMean, ClosestMatchIsTheNearestAndTheFirstOfEquals) {
  const std::vector<std::string> keys = {"rotary_speed_rpm", "feed_force_N", "values", "valuer"};
  std::size_t d = 99;
  EXPECT_EQ(closestMatch("valuez", keys, &d), "values");  // distance 1 to both: the first
  EXPECT_EQ(d, 1u);
  EXPECT_EQ(closestMatch("rotary_speed", keys, &d), "rotary_speed_rpm");
  EXPECT_EQ(d, 4u);
  EXPECT_EQ(closestMatch("x", {}, &d), "");
}

TEST(IoAtomicFile, WritesTheWholeTextAndLeavesNoTemporary) {
  const fs::path dir = test::freshDir("annulus-atomic", "write");
  const fs::path file = dir / "result.json";
  io::writeFileAtomically(file, "first\n");
  io::writeFileAtomically(file, std::string(100000, 'x'));
  EXPECT_EQ(test::readFile(file), std::string(100000, 'x'));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(entries, 1) << "a temporary was left behind";
  io::writeFileAtomically(dir / "job.sh", "#!/bin/sh\n", fs::perms::owner_all);
  EXPECT_EQ(fs::status(dir / "job.sh").permissions() & fs::perms::all, fs::perms::owner_all);
  EXPECT_THROW(io::writeFileAtomically(dir / "no-such-dir" / "f", "x"), std::runtime_error);
}

TEST(CoreProcess, RunCommandCapturesOutputExitCodeAndEnvironment) {
  const process::CommandResult r = process::runCommand(
      {"sh", "-c", "echo out-$ANNULUS_T; echo err >&2; exit 3"}, {"ANNULUS_T=42"}, 10);
  EXPECT_EQ(r.exitCode, 3);
  EXPECT_EQ(r.out, "out-42\n");
  EXPECT_EQ(r.err, "err\n");
  const process::CommandResult missing = process::runCommand({"annulus-no-such-tool"}, {}, 5);
  EXPECT_EQ(missing.exitCode, -1);
  EXPECT_NE(missing.err.find("not installed"), std::string::npos) << missing.err;
  const process::CommandResult slow = process::runCommand({"sleep", "5"}, {}, 0.2);
  EXPECT_EQ(slow.exitCode, -1);
  EXPECT_NE(slow.err.find("killed"), std::string::npos) << slow.err;
}

TEST(CoreProcess, StartedChildWritesItsLogsAndIsWaitedFor) {
  const fs::path dir = test::freshDir("annulus-process", "child");
  process::ChildSpec spec;
  spec.argv = {"sh", "-c", "echo hello $ANNULUS_T; echo oops >&2; kill -9 $$"};
  spec.env = {"ANNULUS_T=7"};
  spec.stdoutPath = (dir / "out.log").string();
  spec.stderrPath = (dir / "err.log").string();
  const pid_t pid = process::startChild(spec);
  ASSERT_GT(pid, 0);
  const process::ChildExit e = process::waitForAnyChild();
  EXPECT_EQ(e.pid, pid);
  EXPECT_FALSE(e.exited);
  EXPECT_EQ(e.signal, 9);
  EXPECT_EQ(e.describe(), "killed by signal 9");
  EXPECT_EQ(test::readFile(dir / "out.log"), "hello 7\n");
  EXPECT_EQ(test::readFile(dir / "err.log"), "oops\n");
  spec.argv = {"sh", "-c", "exit 4"};
  process::startChild(spec);
  EXPECT_EQ(process::waitForAnyChild().describe(), "exit 4");
  spec.stdoutPath = (dir / "missing" / "out.log").string();
  EXPECT_THROW(process::startChild(spec), std::runtime_error);
}

TEST(CouplingFidelityNames, RoundTripAndBadNamesListTheChoices) {
  for (Fidelity f : {Fidelity::AsGiven, Fidelity::Calibration, Fidelity::CalibrationFine,
                     Fidelity::Standard, Fidelity::Fine})
    EXPECT_EQ(parseFidelity(toString(f), "--fidelity"), f);
  for (FluidCoupling c : {FluidCoupling::TwoWay, FluidCoupling::AddedMassOnly})
    EXPECT_EQ(parseFluidModel(toString(c), "--fluid-model"), c);
  try {
    parseFidelity("coarse", "--fidelity");
    FAIL() << "no error for an unknown fidelity";
  } catch (const InputError& e) {
    EXPECT_EQ(e.problems().at(0).path, "--fidelity");
    EXPECT_EQ(e.problems().at(0).message,
              "'coarse' is not one of as_given | calibration | calibration_fine | standard | fine");
  }
  EXPECT_FALSE(fluidCouplingFromString("one-way").has_value());
  EXPECT_TRUE(isTwoWayFluidModelText("two-way MPS strips"));
  EXPECT_FALSE(isTwoWayFluidModelText("added-mass+buoyancy only"));
}

}  // namespace
