// Measured hookload / torque points for the broomstick (broomstick.hpp): a small CSV reader
// that names the line and column of every bad cell.
#include <fstream>
#include <sstream>

#include "annulus/well/broomstick.hpp"
#include "core/yaml_reader.hpp"

namespace annulus::well {
namespace {

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

std::vector<MeasuredPoint> parseMeasuredCsv(const std::string& text, const std::string& source) {
  static const std::vector<std::string> known = {"bit_depth_m", "pick_up_hookload_N",
                                                 "slack_off_hookload_N", "rotating_hookload_N",
                                                 "rotating_torque_Nm"};
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw InputError(source, "empty file; expected a header row");
  const std::vector<std::string> header = splitCsvLine(line);
  std::vector<int> column;  // header position -> index into known
  bool hasDepth = false;
  ProblemList pr;
  for (const std::string& h : header) {
    int k = -1;
    for (std::size_t i = 0; i < known.size(); ++i)
      if (h == known[i]) k = static_cast<int>(i);
    if (k < 0)
      pr.add(source + ":1." + h,
             "unknown column; allowed: bit_depth_m, pick_up_hookload_N, "
             "slack_off_hookload_N, rotating_hookload_N, rotating_torque_Nm");
    hasDepth = hasDepth || k == 0;
    column.push_back(k);
  }
  if (!hasDepth) pr.add(source + ":1", "the header has no bit_depth_m column");
  pr.throwIfAny();
  std::vector<MeasuredPoint> out;
  for (int lineNo = 2; std::getline(in, line); ++lineNo) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> cells = splitCsvLine(line);
    if (cells.size() != header.size()) {
      pr.add(
          source + ":" + std::to_string(lineNo),
          std::to_string(cells.size()) + " cells; the header has " + std::to_string(header.size()));
      continue;
    }
    MeasuredPoint p{std::nan(""), {}, {}, {}, {}};
    std::optional<double>* slots[] = {nullptr, &p.pickUpHookload_N, &p.slackOffHookload_N,
                                      &p.rotatingHookload_N, &p.rotatingTorque_Nm};
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string where = source + ":" + std::to_string(lineNo) + "." + header[c];
      if (cells[c].empty() && column[c] != 0) continue;
      double v = 0;
      if (!yamlio::parseDouble(cells[c], v) || !std::isfinite(v)) {
        pr.add(where, "'" + cells[c] + "' is not a finite number");
        continue;
      }
      if (column[c] == 0) {
        pr.requireRange(where, v, 0.0, 20000.0, "m", true);
        p.bitDepth_m = v;
      } else {
        *slots[column[c]] = v;
      }
    }
    out.push_back(p);
  }
  pr.throwIfAny();
  return out;
}

std::vector<MeasuredPoint> loadMeasuredCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open measurements file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseMeasuredCsv(ss.str(), path);
}

}  // namespace annulus::well
