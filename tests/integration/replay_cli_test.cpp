// `annulus replay` on WITSML 1.4.1.1 logs the tests generate: the done-when log (5,000 rows with
// empty samples, nulls, negative rpm, an out-of-range density channel, WOB in t), decreasing
// index, depth index with per-curve null values, vendor prefixes, malformed rows, a truncated
// file, files that are not WITSML 1.4.1.1, and the same log through a server's StreamAdvisories.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "annulus/well/torque_drag.hpp"
#include "annulus/well/well.hpp"
#include "support/test_helpers.hpp"
#include "support/witsml_generator.hpp"

#ifdef ANNULUS_HAVE_SERVER
#include "server/server.hpp"
#endif

namespace annulus {
namespace {

const std::string kModel = std::string(ANNULUS_SOURCE_DIR) + "/models/slimhole-76mm/model.json";

struct Replay {
  int rc = -1;
  std::string output;
  nlohmann::json summary;
  std::vector<std::string> csv;  // lines
};

Replay replay(const std::filesystem::path& dir, const std::string& xml,
              const std::string& extra = "--model " + kModel) {
  { std::ofstream(dir / "log.xml") << xml; }
  Replay r;
  r.output = test::runShell(std::string(ANNULUS_CLI) + " replay " + (dir / "log.xml").string() +
                                " --out " + (dir / "out").string() + " " + extra + " 2>" +
                                (dir / "stderr.txt").string(),
                            &r.rc);
  r.output += test::readFile(dir / "stderr.txt");
  if (std::filesystem::exists(dir / "out" / "replay.json"))
    r.summary = nlohmann::json::parse(test::readFile(dir / "out" / "replay.json"));
  std::istringstream csv(test::readFile(dir / "out" / "advisories.csv"));
  for (std::string line; std::getline(csv, line);) r.csv.push_back(line);
  return r;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(ReplayCli, DoneWhenLogEveryRowAnsweredEveryRejectedValueListed) {
  const auto dir = test::freshDir("replay", "done-when");
  const test::GeneratedLog log = test::generateWitsmlLog({});
  const Replay r = replay(dir, log.xml);
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_EQ(r.summary["rows"], 5000);
  EXPECT_EQ(r.summary["rows_answered"], 5000);
  EXPECT_EQ(r.summary["rows_skipped"], 0);
  EXPECT_EQ(r.summary["channel_issues_omitted"], 0);
  // Every injected defect is listed with its reason, and nothing else is.
  EXPECT_EQ(r.summary["channel_issues"]["null"], log.injected.at("null"));
  EXPECT_EQ(r.summary["channel_issues"]["implausible"], log.injected.at("implausible"));
  // And the density channel, rejected for 1,000 s, goes stale once its hold (30 s) lapses.
  EXPECT_EQ(r.summary["channel_issues"]["stale"], 1);
  EXPECT_EQ(r.summary["channel_issues"].size(), 3u) << r.summary.dump();
  ASSERT_EQ(r.csv.size(), 5001u);
  const std::string all = test::readFile(dir / "out" / "advisories.csv");
  EXPECT_EQ(count(all, "MDIA implausible (5.56 g/cm3)"), count(all, "5.56 g/cm3"));
  EXPECT_GT(count(all, "RPMA implausible (-300 rpm)"), 10u);
  // WOB in t is read as weight: 40 kN generated as 40 / 9.80665 t comes back as 40,000 N.
  EXPECT_GT(count(all, ",ROTARY_DRILLING,300,40000.000000"), 500u);
  EXPECT_EQ(count(all, "MDIA stale"), 1u);
  for (const char* state : {"ROTARY_DRILLING", "ROTATING_OFF_BOTTOM", "CIRCULATING", "TRIPPING_OUT",
                            "IN_SLIPS", "TRIPPING_IN", "SLIDING"})
    EXPECT_GT(r.summary["rig_states"].value(state, 0), 100) << state << " " << r.summary.dump();
  EXPECT_GT(r.summary["friction_estimates"].get<int>(), 10);
  for (const char* f : {"torque.svg", "friction.svg", "rig_state.svg"})
    EXPECT_GT(std::filesystem::file_size(dir / "out" / f), 1000u) << f;
  EXPECT_NE(r.output.find("ETA"), std::string::npos);
  for (const char* bad : {",nan", ",-nan", ",inf", ",-inf"}) EXPECT_EQ(count(all, bad), 0u) << bad;
}

TEST(ReplayCli, DecreasingTimeIndexReplaysInTimeOrder) {
  const auto dir = test::freshDir("replay", "decreasing");
  test::LogSpec spec;
  spec.rows = 200;
  spec.decreasing = true;
  const Replay r = replay(dir, test::generateWitsmlLog(spec).xml);
  ASSERT_EQ(r.rc, 0) << r.output;
  ASSERT_EQ(r.csv.size(), 201u);
  EXPECT_EQ(r.csv[1].substr(0, 4), "200,");  // the last row of the file is the earliest
  EXPECT_NE(r.csv[1].find("2024-03-01T00:00:00.000Z"), std::string::npos) << r.csv[1];
}

TEST(ReplayCli, VendorPrefixesMapToTheirChannels) {
  const auto dir = test::freshDir("replay", "vendor");
  test::LogSpec spec;
  spec.rows = 100;
  spec.vendorPrefix = true;
  spec.emptyFraction = spec.nullFraction = spec.negativeRpmFraction = 0;
  const Replay r = replay(dir, test::generateWitsmlLog(spec).xml);
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_EQ(r.summary["channel_issues"].size(), 0u) << r.summary.dump();
  EXPECT_EQ(r.summary["rig_states"]["ROTARY_DRILLING"], 15);        // the first seventh of the log
  EXPECT_NE(r.csv[1].find(",12,"), std::string::npos) << r.csv[1];  // GS_TQA 0.012 kN.m
}

const char* kDepthLog = R"(<?xml version="1.0"?>
<logs xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
 <log uid="d1"><name>Depth log</name><indexType>measured depth</indexType>
  <direction>decreasing</direction><indexCurve>DEPT</indexCurve>
  <logCurveInfo uid="DEPT"><mnemonic>DEPT</mnemonic><unit>ft</unit></logCurveInfo>
  <logCurveInfo uid="RPMA"><mnemonic>RPMA</mnemonic><unit>rpm</unit>
   <nullValue>-1</nullValue></logCurveInfo>
  <logCurveInfo uid="WOBA"><mnemonic>WOBA</mnemonic><unit>klbm</unit></logCurveInfo>
  <logCurveInfo uid="XTEMP"><mnemonic>XTEMP</mnemonic><unit>degC</unit></logCurveInfo>
  <logData><mnemonicList>DEPT,RPMA,WOBA,XTEMP</mnemonicList><unitList>ft,rpm,klbm,degC</unitList>
   <data>1000,120,10,40</data>
   <data>999,-1,10,40</data>
   <data>998,120,10</data>
   <data>997,abc,,40</data>
  </logData></log></logs>
)";

TEST(ReplayCli, DepthLogNullsPerCurveMassUnitsAndMalformedRows) {
  const auto dir = test::freshDir("replay", "depth");
  const Replay r = replay(dir, kDepthLog);
  ASSERT_EQ(r.rc, 0) << r.output;
  ASSERT_EQ(r.csv.size(), 5u);
  EXPECT_EQ(r.summary["rows_skipped"], 1);
  EXPECT_NE(r.csv[3].find("3 values for 4 curves"), std::string::npos) << r.csv[3];
  EXPECT_NE(r.output.find("row 3 skipped"), std::string::npos) << r.output;
  EXPECT_NE(r.csv[1].find(",304.8,"), std::string::npos) << r.csv[1];  // 1000 ft
  // 10 klbm read as weight: 10 * 453.59237 * 9.80665 N.
  EXPECT_NE(r.csv[1].find(",44482.216"), std::string::npos) << r.csv[1];
  EXPECT_NE(r.csv[1].find("XTEMP unknown_mnemonic"), std::string::npos) << r.csv[1];
  EXPECT_NE(r.csv[2].find("RPMA null (-1 rpm)"), std::string::npos) << r.csv[2];
  EXPECT_NE(r.csv[4].find("RPMA null (no value rpm)"), std::string::npos) << r.csv[4];
  EXPECT_NE(r.csv[4].find("WOBA null"), std::string::npos) << r.csv[4];
  EXPECT_EQ(r.summary["channel_issues"]["null"], 3);
}

TEST(ReplayCli, ATruncatedFileReplaysTheRowsBeforeTheCut) {
  const auto dir = test::freshDir("replay", "truncated");
  test::LogSpec spec;
  spec.rows = 300;
  std::string xml = test::generateWitsmlLog(spec).xml;
  xml.resize(xml.size() / 2);
  const Replay r = replay(dir, xml);
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("ends early"), std::string::npos) << r.output;
  EXPECT_FALSE(r.summary["truncated"].get<std::string>().empty());
  EXPECT_GT(r.summary["rows_answered"].get<int>(), 50);
  EXPECT_LE(r.summary["rows_skipped"].get<int>(), 1);  // at most the row cut in two
}

TEST(ReplayCli, NotWitsml1411IsBadInputNamingTheElement) {
  const auto dir = test::freshDir("replay", "notwitsml");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"<foo/>", "<foo>"},
      {"<logs version=\"1.3.1.1\"><log/></logs>", "logs@version"},
      {"<logs version=\"1.4.1.1\"><log><indexType>date time</indexType><logData/></log></logs>",
       "logs/log[0]/logData/mnemonicList"},
      {"<logs version=\"1.4.1.1\"></logs>", "logs/log"},
      {"not xml at all", "not well-formed XML"}};
  for (const auto& [xml, named] : cases) {
    const Replay r = replay(dir, xml);
    EXPECT_EQ(r.rc, 2) << xml << "\n" << r.output;
    EXPECT_NE(r.output.find(named), std::string::npos) << named << "\n" << r.output;
  }
}

TEST(ReplayCli, AMapFileAddsAliasesAndRanges) {
  const auto dir = test::freshDir("replay", "map");
  std::ofstream(dir / "map.yaml")
      << "aliases: {XTEMP: TQA}\nranges: {RPMA: {min: 0, max: 100, unit: rpm}}\n";
  const Replay r =
      replay(dir, kDepthLog, "--model " + kModel + " --map " + (dir / "map.yaml").string());
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.csv[1].find("RPMA implausible (120 rpm)"), std::string::npos) << r.csv[1];
  EXPECT_NE(r.csv[1].find("XTEMP unknown_unit"), std::string::npos) << r.csv[1];  // degC: no torque
  std::ofstream(dir / "bad.yaml") << "aliases: {XTEMP: NOPE}\n";
  const Replay bad =
      replay(dir, kDepthLog, "--model " + kModel + " --map " + (dir / "bad.yaml").string());
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.output.find("aliases.XTEMP"), std::string::npos) << bad.output;
}

const std::string kJWell = std::string(ANNULUS_SOURCE_DIR) + "/models/wells/j-well.yaml";

// The j-well's soft-string figure (kN or kN m) at a bit depth, open-hole friction mu.
double jWellFigure(well::OperationKind k, double bit_m, double mu) {
  static const well::Well w = well::loadWellFile(kJWell);
  well::Operation op;
  op.kind = k;
  op.casedFriction = 0.20;
  op.openFriction = mu;
  const auto r = well::solve(well::buildGrid(w, well::Trajectory(w.survey), bit_m), op, false);
  return 1e-3 * (k == well::OperationKind::RotatingOffBottom ? r.surfaceTorque_Nm : r.hookload_N);
}

// The generated drilling sequence at 2,500 m in the j-well, with TQA off bottom and HKLA while
// tripping from the well's soft-string at open-hole friction 0.28 (plus a 300 kN block).
test::LogSpec jWellLog() {
  test::LogSpec spec;
  spec.rows = 1400;  // 200 rows a phase
  spec.emptyFraction = spec.nullFraction = spec.negativeRpmFraction = 0;
  spec.densityOutOfRange = false;
  spec.startDepth_m = 2500.0;
  spec.torque_kNm = [](int phase, double bit) -> std::optional<double> {
    if (phase != 1) return std::nullopt;
    return jWellFigure(well::OperationKind::RotatingOffBottom, bit, 0.28);
  };
  spec.hookload_kN = [](int phase, double bit) -> std::optional<double> {
    if (phase == 3) return jWellFigure(well::OperationKind::PickUp, bit, 0.28) + 300.0;
    if (phase == 5) return jWellFigure(well::OperationKind::SlackOff, bit, 0.28) + 300.0;
    return std::nullopt;
  };
  return spec;
}

TEST(ReplayCli, WithAWellTheFrictionVersusDepthLogRecoversTheGeneratingFriction) {
  const auto dir = test::freshDir("replay", "well");
  const Replay r = replay(dir, test::generateWitsmlLog(jWellLog()).xml,
                          "--model " + kModel + " --well " + kJWell + " --block-weight 300000");
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_EQ(r.summary["well"], "j-well");
  EXPECT_GT(r.summary["friction_log_points"].get<int>(), 30) << r.summary.dump();
  std::istringstream log(test::readFile(dir / "out" / "friction_log.csv"));
  std::string line;
  std::getline(log, line);
  EXPECT_EQ(line, "row,time_utc,bit_depth_m,operation,hole,friction,friction_sigma,at_bound");
  std::map<std::string, int> seen;
  while (std::getline(log, line)) {
    std::vector<std::string> c;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) c.push_back(cell);
    ASSERT_EQ(c.size(), 8u) << line;
    const double depth = std::stod(c[2]), mu = std::stod(c[5]), sigma = std::stod(c[6]);
    EXPECT_GT(depth, 2400.0) << line;
    EXPECT_LT(depth, 2510.0) << line;
    EXPECT_EQ(c[4], "open") << line;
    EXPECT_GT(sigma, 0.0) << line;
    ++seen[c[3]];
    // Off bottom and tripping the figures are the well's own at 0.28; windows of 10 frames at
    // their mean depth and figure give it back within 0.003. The drilling rows carry the
    // generator's 12 N m, below the well's bit torque alone: 0, at the bound.
    if (c[3] != "drilling") {
      EXPECT_NEAR(mu, 0.28, 3e-3) << line;
      EXPECT_EQ(c[7], "false") << line;
    } else {
      EXPECT_EQ(mu, 0.0) << line;
      EXPECT_EQ(c[7], "true") << line;
    }
  }
  for (const char* op : {"rotating_off_bottom", "pick_up", "slack_off"})
    EXPECT_GE(seen[op], 10) << op;
  EXPECT_GT(std::filesystem::file_size(dir / "out" / "friction_log.svg"), 1000u);
  // The advisories carry the well's expected figure: tripping out, the pick-up hookload.
  const std::string all = test::readFile(dir / "out" / "advisories.csv");
  EXPECT_GT(count(all, ",TRIPPING_OUT,"), 150u);
  EXPECT_GT(count(all, ",pick_up,"), 150u);
  EXPECT_NE(all.find("well j-well, bit at"), std::string::npos);
  EXPECT_EQ(all.find("no well configured"), std::string::npos);
}

TEST(ReplayCli, WithoutAWellThereIsNoFrictionLogAndTheNoteSaysSo) {
  const auto dir = test::freshDir("replay", "nowell");
  test::LogSpec spec = jWellLog();
  spec.torque_kNm = nullptr;
  spec.hookload_kN = nullptr;
  const Replay r = replay(dir, test::generateWitsmlLog(spec).xml);
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_TRUE(r.summary["well"].is_null());
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "friction_log.csv"));
  EXPECT_NE(test::readFile(dir / "out" / "advisories.csv").find("no well configured"),
            std::string::npos);
}

TEST(ReplayCli, ABadWellFileExitsTwoNamingTheEntry) {
  const auto dir = test::freshDir("replay", "badwell");
  std::string well = test::readFile(kJWell);
  well.replace(well.find("[1600, 60, 45]"), 14, "[900, 60, 45]");
  std::ofstream(dir / "bad.yaml") << well;
  test::LogSpec spec;
  spec.rows = 20;
  const Replay r = replay(dir, test::generateWitsmlLog(spec).xml,
                          "--model " + kModel + " --well " + (dir / "bad.yaml").string());
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("well.survey_md_inc_azi[2].md_m"), std::string::npos) << r.output;
}

#ifdef ANNULUS_HAVE_SERVER
// A loopback server on the shipped model, its data under dir.
server::ServerConfig replayServerConfig(const std::filesystem::path& dir) {
  server::ServerConfig c;
  c.listenAddress = "127.0.0.1:0";
  c.metricsAddress = "127.0.0.1:0";
  c.modelPath = kModel;
  c.dataDir = (dir / "data").string();
  return c;
}

TEST(ReplayCli, TheSameLogWithAWellThroughAServerGivesTheSameFrictionLog) {
  const auto dir = test::freshDir("replay", "well-server");
  server::Server s(replayServerConfig(dir));
  const std::string xml = test::generateWitsmlLog(jWellLog()).xml;
  const std::string flags = "--model " + kModel + " --well " + kJWell + " --block-weight 300000";
  const auto inDir = test::freshDir("replay", "well-local");
  const Replay a = replay(inDir, xml, flags);
  const Replay b = replay(dir, xml, flags + " --server " + s.grpcTarget());
  ASSERT_EQ(a.rc, 0) << a.output;
  ASSERT_EQ(b.rc, 0) << b.output;
  EXPECT_EQ(a.summary["friction_log_points"], b.summary["friction_log_points"]);
  EXPECT_EQ(test::readFile(inDir / "out" / "friction_log.csv"),
            test::readFile(dir / "out" / "friction_log.csv"));
}

TEST(ReplayCli, TheSameLogThroughAServersStreamAdvisoriesGivesTheSameAnswers) {
  const auto dir = test::freshDir("replay", "server");
  server::Server s(replayServerConfig(dir));
  test::LogSpec spec;
  spec.rows = 1000;
  const test::GeneratedLog log = test::generateWitsmlLog(spec);
  const auto inDir = test::freshDir("replay", "server-local");
  const Replay a = replay(inDir, log.xml);
  const Replay b = replay(dir, log.xml, "--model " + kModel + " --server " + s.grpcTarget());
  ASSERT_EQ(a.rc, 0) << a.output;
  ASSERT_EQ(b.rc, 0) << b.output;
  EXPECT_EQ(b.summary["rows_answered"], 1000);
  EXPECT_EQ(a.summary["channel_issues"], b.summary["channel_issues"]);
  EXPECT_EQ(a.summary["rig_states"], b.summary["rig_states"]);
  EXPECT_EQ(a.summary["friction_estimates"], b.summary["friction_estimates"]);
  ASSERT_EQ(a.csv.size(), b.csv.size());
  for (std::size_t i = 1; i < a.csv.size(); i += 97) {
    // The rig state and the inputs agree row by row (columns 5 to 11).
    auto cut = [](const std::string& line) {
      std::size_t p = 0;
      for (int k = 0; k < 4; ++k) p = line.find(',', p) + 1;
      std::size_t q = p;
      for (int k = 0; k < 7; ++k) q = line.find(',', q) + 1;
      return line.substr(p, q - p);
    };
    EXPECT_EQ(cut(a.csv[i]), cut(b.csv[i])) << i;
  }
}
#endif

}  // namespace
}  // namespace annulus
