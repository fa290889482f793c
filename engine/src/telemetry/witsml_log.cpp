#include "annulus/telemetry/witsml_log.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <pugixml.hpp>
#include <sstream>

#include "annulus/core/error.hpp"
#include "annulus/units/units.hpp"

namespace annulus::telemetry {

namespace {

std::string trim(std::string_view s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string_view::npos) return {};
  const auto b = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(a, b - a + 1));
}

std::vector<std::string> splitCommas(std::string_view s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t c = s.find(',', start);
    out.push_back(
        trim(s.substr(start, c == std::string_view::npos ? s.size() - start : c - start)));
    if (c == std::string_view::npos) break;
    start = c + 1;
  }
  return out;
}

std::string childText(const pugi::xml_node& n, const char* name) {
  return trim(n.child(name).text().as_string());
}

std::optional<double> parseDouble(const std::string& s) {
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const char* first = s.data();
  if (*first == '+') ++first;
  const auto [p, ec] = std::from_chars(first, s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

pugi::xml_node requireChild(const pugi::xml_node& n, const char* name, const std::string& path) {
  const pugi::xml_node c = n.child(name);
  if (!c)
    throw InputError(path + "/" + name,
                     std::string("missing: a WITSML 1.4.1.1 log needs <") + name + "> here");
  return c;
}

// The curves of logData's mnemonicList, with units from unitList (else logCurveInfo) and null
// values from logCurveInfo (else the log's nullValue).
std::vector<WitsmlCurve> curvesOf(const pugi::xml_node& log, const pugi::xml_node& data,
                                  const std::string& path) {
  const auto mnemonics =
      splitCommas(requireChild(data, "mnemonicList", path + "/logData").text().as_string());
  std::vector<std::string> units;
  if (data.child("unitList")) units = splitCommas(data.child("unitList").text().as_string());
  if (!units.empty() && units.size() != mnemonics.size())
    throw InputError(path + "/logData/unitList", std::to_string(units.size()) + " units for " +
                                                     std::to_string(mnemonics.size()) +
                                                     " mnemonics in mnemonicList");
  const std::string logNull = childText(log, "nullValue");
  std::vector<WitsmlCurve> curves;
  for (std::size_t i = 0; i < mnemonics.size(); ++i) {
    WitsmlCurve c;
    c.mnemonic = mnemonics[i];
    if (c.mnemonic.empty())
      throw InputError(path + "/logData/mnemonicList", "entry " + std::to_string(i) + " is empty");
    if (!logNull.empty()) c.nullValue = logNull;
    for (const pugi::xml_node info : log.children("logCurveInfo")) {
      if (childText(info, "mnemonic") != c.mnemonic) continue;
      c.unit = childText(info, "unit");
      if (const std::string n = childText(info, "nullValue"); !n.empty()) c.nullValue = n;
      c.dateTime = childText(info, "typeLogData") == "date time";
    }
    if (!units.empty()) c.unit = units[i];
    if (c.unit == "unitless") c.unit.clear();
    curves.push_back(std::move(c));
  }
  return curves;
}

void readIndex(const pugi::xml_node& log, const std::string& path, WitsmlLog& out) {
  const std::string type = childText(log, "indexType");
  if (type == "date time" || type == "elapsed time") {
    out.timeIndex = true;
  } else if (type == "measured depth" || type == "vertical depth" || type == "other") {
    out.timeIndex = false;
  } else {
    throw InputError(path + "/indexType",
                     "'" + type +
                         "' is not a WITSML 1.4.1.1 index type; allowed: date time, "
                         "elapsed time, measured depth, vertical depth, other");
  }
  const std::string indexCurve = childText(log, "indexCurve");
  const auto it = std::find_if(out.curves.begin(), out.curves.end(),
                               [&](const WitsmlCurve& c) { return c.mnemonic == indexCurve; });
  if (it == out.curves.end())
    throw InputError(path + "/indexCurve", "'" + indexCurve + "' is not in logData/mnemonicList");
  out.indexColumn = static_cast<std::size_t>(it - out.curves.begin());
  if (out.timeIndex && type == "date time") it->dateTime = true;
  out.decreasing = childText(log, "direction") == "decreasing";
}

}  // namespace

WitsmlLog parseWitsmlLog(const std::string& xml, const std::string& source) {
  pugi::xml_document doc;
  const pugi::xml_parse_result r = doc.load_buffer(xml.data(), xml.size());
  WitsmlLog out;
  if (!r) {
    out.truncated = std::string(r.description()) + " at byte " + std::to_string(r.offset);
    if (!doc.child("logs")) throw InputError(source, "not well-formed XML: " + out.truncated);
  }
  const pugi::xml_node logs = doc.child("logs");
  if (!logs) {
    const std::string root = doc.document_element() ? doc.document_element().name() : "(none)";
    throw InputError("<" + root + ">",
                     "the root element is <" + root + ">; a WITSML 1.4.1.1 log file has <logs>");
  }
  const std::string version = logs.attribute("version").as_string();
  if (version != "1.4.1.1")
    throw InputError("logs@version", "'" + version + "' is not 1.4.1.1 (WITSML 1.4.1.1 required)");
  const pugi::xml_node log = logs.child("log");
  if (!log) throw InputError("logs/log", "missing: the file holds no <log>");
  const std::string path = "logs/log[0]";
  out.logsInFile = static_cast<std::size_t>(
      std::distance(logs.children("log").begin(), logs.children("log").end()));
  out.name = childText(log, "name");
  const pugi::xml_node data = requireChild(log, "logData", path);
  out.curves = curvesOf(log, data, path);
  readIndex(log, path, out);
  for (const pugi::xml_node d : data.children("data")) out.rows.emplace_back(d.text().as_string());
  return out;
}

WitsmlLog readWitsmlLog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the log file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseWitsmlLog(ss.str(), path);
}

WitsmlRow rowToFrame(const WitsmlLog& log, const std::string& row) {
  WitsmlRow out;
  const std::vector<std::string> values = splitCommas(row);
  if (values.size() != log.curves.size()) {
    out.error = std::to_string(values.size()) + " values for " + std::to_string(log.curves.size()) +
                " curves in mnemonicList";
    return out;
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    const WitsmlCurve& c = log.curves[i];
    const std::string& v = values[i];
    if (c.dateTime) {
      if (!out.frame.time_unix_ms) out.frame.time_unix_ms = parseIsoTime_ms(v);
      continue;
    }
    RawChannel ch{c.mnemonic, parseDouble(v), c.unit, false};
    if (!v.empty()) {
      const bool isNull =
          c.nullValue && (v == *c.nullValue || (ch.value && parseDouble(*c.nullValue) == ch.value));
      ch.sourceNull = isNull || !ch.value;  // the curve's null value, or text that is no number
    }
    if (i == log.indexColumn && !log.timeIndex) {
      try {
        if (ch.value && !ch.sourceNull)
          out.indexDepth_m =
              units::toSI(*ch.value, c.unit.empty() ? "m" : c.unit, units::Quantity::Length);
      } catch (const InputError&) {
      }
      if (!units::findChannel(c.mnemonic)) continue;  // a bare depth index is not a channel
    }
    if (i == log.indexColumn && log.timeIndex) {
      if (ch.value)
        out.frame.time_unix_ms = static_cast<std::int64_t>(std::llround(*ch.value * 1e3));
      continue;  // elapsed time in s
    }
    out.frame.channels.push_back(std::move(ch));
  }
  if (log.timeIndex && !out.frame.time_unix_ms)
    out.error = "the time index '" + values[log.indexColumn] + "' is not an ISO 8601 date-time";
  return out;
}

std::optional<std::int64_t> parseIsoTime_ms(const std::string& t) {
  int Y, M, D, h, m;
  double s;
  int n = 0;
  if (std::sscanf(t.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%n", &Y, &M, &D, &h, &m, &s, &n) != 6)
    return std::nullopt;
  if (M < 1 || M > 12 || D < 1 || D > 31 || h > 23 || m > 59 || !(s >= 0 && s < 61))
    return std::nullopt;
  int offset_min = 0;
  const std::string rest = t.substr(static_cast<std::size_t>(n));
  if (rest == "Z" || rest.empty()) {
  } else if ((rest[0] == '+' || rest[0] == '-') && rest.size() == 6 && rest[3] == ':') {
    const int oh = std::atoi(rest.substr(1, 2).c_str()), om = std::atoi(rest.substr(4, 2).c_str());
    offset_min = (rest[0] == '+' ? 1 : -1) * (60 * oh + om);
  } else {
    return std::nullopt;
  }
  // Days from the civil date (H. Hinnant's algorithm, proleptic Gregorian).
  const int y = Y - (M <= 2);
  const int era = (y >= 0 ? y : y - 399) / 400;
  const int yoe = y - era * 400;
  const int doy = (153 * (M + (M > 2 ? -3 : 9)) + 2) / 5 + D - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const std::int64_t days = static_cast<std::int64_t>(era) * 146097 + doe - 719468;
  const double secs =
      static_cast<double>(days) * 86400.0 + h * 3600.0 + m * 60.0 + s - offset_min * 60.0;
  return static_cast<std::int64_t>(std::llround(secs * 1e3));
}

}  // namespace annulus::telemetry
