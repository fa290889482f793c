#pragma once
// Small helpers shared by the integration tests: scratch directories, shell commands with their
// output, files as text, and a short dry version of the paper-benchmark scenario.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace annulus::test {

// An empty directory under the temp dir, unique to this test process.
inline std::filesystem::path freshDir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  (prefix + "-" + name + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// Runs `cmd` with /bin/sh; stdout and stderr together; the exit code in *rc.
inline std::string runShell(const std::string& cmd, int* rc) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  if (rc) *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The paper-benchmark scenario without its fluid block, shortened (runs in about a second).
inline std::string dryScenario(const std::string& sourceDir, double endTime_s, int elements) {
  std::string y = readFile(sourceDir + "/models/scenarios/paper-benchmark.yaml");
  const auto a = y.find("fluid:"), b = y.find("operation:");
  y.erase(a, b - a);
  auto rep = [&](const std::string& from, const std::string& to) {
    y.replace(y.find(from), from.size(), to);
  };
  rep("elements: 200", "elements: " + std::to_string(elements));
  rep("end_time_s: 3.0", "end_time_s: " + std::to_string(endTime_s));
  rep("output_interval_s: 0.01", "output_interval_s: " + std::to_string(endTime_s / 20));
  return y;
}

// The paper-benchmark scenario made a short vertical two-way run (4 m, 16 elements, 2 strips at
// 0.6 mm, 4 ms): the pipe stays near the axis, so it exercises the whole coupled path quickly.
inline std::string shortVerticalWetScenario(const std::string& sourceDir) {
  std::string y = readFile(sourceDir + "/models/scenarios/paper-benchmark.yaml");
  auto rep = [&](const std::string& from, const std::string& to) {
    const auto at = y.find(from);
    if (at == std::string::npos)
      throw std::runtime_error("shortVerticalWetScenario: no '" + from + "'");
    y.replace(at, from.size(), to);
  };
  rep("inclination_deg: 90.0", "inclination_deg: 0.0");
  rep("length_m: 20.0", "length_m: 4.0");
  rep("elements: 200", "elements: 16");
  rep("particle_spacing_m: 0.0003", "particle_spacing_m: 0.0006");
  rep("strips: 10", "strips: 2");
  rep("end_time_s: 3.0", "end_time_s: 0.004");
  rep("output_interval_s: 0.01", "output_interval_s: 0.002");
  return y;
}

}  // namespace annulus::test
