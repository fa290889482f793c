// `cmake --install` puts headers, the library and a CMake package in place; a separate consumer
// project finds it with find_package(annulus) and links annulus::engine (issue: embedding).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace {
std::pair<int, std::string> sh(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}
}  // namespace

TEST(InstallConsumer, FindPackageAndLinkEngine) {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(testing::TempDir()) / "annulus-install-test";
  fs::remove_all(root);
  fs::create_directories(root);
  const std::string prefix = (root / "prefix").string();
  const std::string buildDir = fs::path(ANNULUS_CLI).parent_path().parent_path().string();
  auto [rc1, out1] = sh("cmake --install " + buildDir + " --prefix " + prefix);
  ASSERT_EQ(rc1, 0) << out1;
  ASSERT_TRUE(fs::exists(prefix + "/include/annulus/advisory/advisor.hpp"));
  ASSERT_TRUE(fs::exists(prefix + "/lib/cmake/annulus/annulusConfig.cmake"));
  const std::string cb = (root / "consumer-build").string();
#ifdef ANNULUS_SANITIZED
  const std::string sanitize = " -DCMAKE_CXX_FLAGS=-fsanitize=address,undefined";
#else
  const std::string sanitize;
#endif
  auto [rc2, out2] =
      sh("cmake -S " ANNULUS_SOURCE_DIR "/tests/consumer -B " + cb +
         " -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=" + prefix + sanitize);
  ASSERT_EQ(rc2, 0) << out2;
  auto [rc3, out3] = sh("cmake --build " + cb);
  ASSERT_EQ(rc3, 0) << out3;
  auto [rc4, out4] = sh(cb + "/consumer " ANNULUS_SOURCE_DIR
                             "/models/scenarios/paper-benchmark.yaml " ANNULUS_SOURCE_DIR
                             "/models/advisory/field-strategies.yaml");
  ASSERT_EQ(rc4, 0) << out4;
  EXPECT_NE(out4.find("R0_mm=539.6"), std::string::npos) << out4;
  // High friction, hard formation, and the default point's flow (0) and viscosity (1e-6).
  EXPECT_NE(out4.find("rules_fired=4"), std::string::npos) << out4;
  EXPECT_NE(out4.find("kft.lbf=1355.818"), std::string::npos) << out4;
}
