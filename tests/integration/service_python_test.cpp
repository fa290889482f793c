// Runs the Python halves of the service tests (Debian's /usr/bin/python3 with python3-grpcio; the
// python3 first on PATH may be another interpreter) against the built `annulus` binary.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <iostream>
#include <string>

namespace {

int runScript(const std::string& script, std::string& output, const std::string& extra = "") {
  const std::string cmd = "/usr/bin/python3 " + std::string(ANNULUS_SOURCE_DIR) +
                          "/tests/integration/" + script + " --cli " + ANNULUS_CLI + " --source " +
                          ANNULUS_SOURCE_DIR + extra + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) output.append(buf, n);
  const int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

// Predict, a bad request with google.rpc.BadRequest, grpc.health.v1 and server reflection from
// a Python grpcio client; SIGTERM exits 0.
TEST(ServicePythonTest, PythonClientCallsPredictBadRequestHealthAndReflection) {
  std::string out;
  EXPECT_EQ(runScript("service_client_test.py", out), 0) << out;
}

// promtool on deploy/prometheus, a real Prometheus scraping `annulus serve` and answering every
// Grafana panel query with data, and the built-in dashboard rendered by headless Chromium.
TEST(ServicePythonTest, PrometheusGrafanaQueriesAndDashboardScreenshotShowData) {
  std::string out;
  EXPECT_EQ(runScript("service_observability_test.py", out), 0) << out;
}

// The hostile-client suite (tests/integration/service_hostile_test.py): raw-bytes fuzz of every
// method, an amplification request, reloads of a FIFO, half-open HTTP requests, a soak with its
// RSS growth, and SIGTERM with streams, watches and reloads open (exit within 5 s).
TEST(ServicePythonTest, HostileClientsGetProperStatusesAndTheServerStopsInTime) {
  std::string out;
#ifdef ANNULUS_SANITIZED
  const std::string sanitized = " --sanitized";  // RSS growth is not checked under ASan
#else
  const std::string sanitized;
#endif
  EXPECT_EQ(runScript("service_hostile_test.py", out, sanitized), 0) << out;
  std::cout << out;
}
