#pragma once
// A generated WITSML 1.4.1.1 drilling log for the replay tests: a drilling sequence (rotary
// drilling, rotating off bottom, circulating, tripping out, in slips, tripping in, sliding) with
// the defects real feeds carry, seeded, and the number of each defect it injected.
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace annulus::test {

struct LogSpec {
  int rows = 5000;
  double emptyFraction = 0.10;  // empty samples
  double nullFraction = 0.02;   // -999.25
  double negativeRpmFraction = 0.01;
  bool densityOutOfRange = true;  // MDIA 5.56 g/cm3 on rows [2000, 3000)
  bool wobInTonnes = true;        // WOBA and HKLA in t
  bool vendorPrefix = false;      // GS_TQA, GS_RPM, GS_SWOB, GS_HKLD, GS_TFLO, GS_SPPA, GS_CDIA
  bool decreasing = false;        // rows from the latest to the earliest
  unsigned seed = 42;
  double startDepth_m = 1500.0;  // hole (and bit) depth at the first row
  // When set: TQA in kN.m and HKLA in kN for a phase (0 drill .. 6 slide) at a bit depth,
  // e.g. a well's soft-string figures; nothing returned keeps the generator's own.
  std::function<std::optional<double>(int phase, double bit_m)> torque_kNm, hookload_kN;
};

struct GeneratedLog {
  std::string xml;
  std::map<std::string, int> injected;  // "null" / "implausible" -> count
};

inline std::string isoOf(long long t_s) {
  const long long days = t_s / 86400, sod = t_s % 86400;
  // 2024-03-01 is day 19783 since the epoch; the log stays within March.
  char buf[64];
  std::snprintf(buf, sizeof buf, "2024-03-%02lldT%02lld:%02lld:%02lld.000Z", days - 19783 + 1,
                sod / 3600, (sod / 60) % 60, sod % 60);
  return buf;
}

inline GeneratedLog generateWitsmlLog(const LogSpec& spec) {
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<std::string> mn =
      spec.vendorPrefix
          ? std::vector<std::string>{"TIME",   "DBTM",   "DMEA",    "BPOS",    "GS_HKLD", "GS_SWOB",
                                     "GS_RPM", "GS_TQA", "GS_TFLO", "GS_SPPA", "GS_CDIA"}
          : std::vector<std::string>{"TIME", "DBTM", "DMEA", "BPOS", "HKLA", "WOBA",
                                     "RPMA", "TQA",  "MFIA", "SPPA", "MDIA"};
  const std::string force = spec.wobInTonnes ? "t" : "kN";
  const std::vector<std::string> un = {"unitless", "m",    "m",     "m",   force,  force,
                                       "rpm",      "kN.m", "L/min", "kPa", "g/cm3"};
  GeneratedLog g;
  std::vector<std::string> rows;
  double hole = spec.startDepth_m, bit = spec.startDepth_m, block = 25.0;
  const long long t0 = 1709251200;  // 2024-03-01T00:00:00Z
  for (int i = 0; i < spec.rows; ++i) {
    const int phase =
        i * 7 / spec.rows;  // 0 drill, 1 off bottom, 2 circ, 3 out, 4 slips, 5 in, 6 slide
    double rpm = 0, wob_kN = 0, flow = 0, torque = 0.002, hook_kN = 400;  // torque kN.m
    if (phase == 0 || phase == 6) {
      hole += 0.01;
      bit = hole;
      block -= 0.01;
      wob_kN = 40;
      flow = 50;
      rpm = phase == 0 ? 300 : 0;
      torque = phase == 0 ? 0.012 : 0.002;  // the slim-hole model's scale
    } else if (phase == 1) {
      bit = hole - 2.0;
      rpm = 300;
      flow = 50;
      torque = 0.010;
    } else if (phase == 2) {
      flow = 50;
    } else if (phase == 3) {
      bit -= 0.3;
      block += 0.3;
      if (block > 40) block = 5;
    } else if (phase == 4) {
      hook_kN = 80;
    } else {
      bit = std::min(hole - 2.0, bit + 0.3);
      block -= 0.3;
      if (block < 5) block = 40;
    }
    if (spec.torque_kNm)
      if (const auto t = spec.torque_kNm(phase, bit)) torque = *t;
    if (spec.hookload_kN)
      if (const auto h = spec.hookload_kN(phase, bit)) hook_kN = *h;
    const double tonne_kN = 9.80665;
    const double wob = spec.wobInTonnes ? wob_kN / tonne_kN : wob_kN;
    const double hook = spec.wobInTonnes ? hook_kN / tonne_kN : hook_kN;
    const bool badDensity = spec.densityOutOfRange && i >= 2000 && i < 3000;
    std::vector<double> v = {bit, hole,   block, hook, wob,
                             rpm, torque, flow,  2000, badDensity ? 5.56 : 1.2};
    bool negRpm = false;
    if (rpm > 0 && u(rng) < spec.negativeRpmFraction) v[5] = -rpm, negRpm = true;
    std::string row = isoOf(t0 + i);
    for (std::size_t c = 0; c < v.size(); ++c) {
      const double r = u(rng);
      row += ",";
      if (r < spec.emptyFraction) {
        ++g.injected["null"];
      } else if (r < spec.emptyFraction + spec.nullFraction) {
        row += "-999.25";
        ++g.injected["null"];
      } else {
        std::ostringstream os;
        os.precision(10);
        os << v[c];
        row += os.str();
        if ((c == 5 && negRpm) || (c == 9 && badDensity)) ++g.injected["implausible"];
      }
    }
    rows.push_back(row);
  }
  if (spec.decreasing) std::reverse(rows.begin(), rows.end());
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<logs xmlns=\"http://www.witsml.org/schemas/1series\" version=\"1.4.1.1\">\n"
    << " <log uidWell=\"w1\" uidWellbore=\"wb1\" uid=\"l1\">\n"
    << "  <nameWell>Test well</nameWell><nameWellbore>Main</nameWellbore><name>Time log</name>\n"
    << "  <indexType>date time</indexType>\n"
    << "  <direction>" << (spec.decreasing ? "decreasing" : "increasing") << "</direction>\n"
    << "  <indexCurve>TIME</indexCurve>\n  <nullValue>-999.25</nullValue>\n";
  for (std::size_t c = 0; c < mn.size(); ++c)
    x << "  <logCurveInfo uid=\"" << mn[c] << "\"><mnemonic>" << mn[c] << "</mnemonic><unit>"
      << un[c] << "</unit><typeLogData>" << (c == 0 ? "date time" : "double")
      << "</typeLogData></logCurveInfo>\n";
  x << "  <logData>\n   <mnemonicList>";
  for (std::size_t c = 0; c < mn.size(); ++c) x << (c ? "," : "") << mn[c];
  x << "</mnemonicList>\n   <unitList>";
  for (std::size_t c = 0; c < un.size(); ++c) x << (c ? "," : "") << un[c];
  x << "</unitList>\n";
  for (const auto& r : rows) x << "   <data>" << r << "</data>\n";
  x << "  </logData>\n </log>\n</logs>\n";
  g.xml = x.str();
  return g;
}

}  // namespace annulus::test
