#pragma once
// WITSML 1.4.1.1 `<logs>/<log>` reader (docs/physics.md sec. 11): logCurveInfo (mnemonic, unit,
// nullValue), logData with mnemonicList, unitList and comma-separated data rows, index by time or
// depth, increasing or decreasing. Each data row becomes a telemetry Frame for the pipeline.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "annulus/telemetry/frame.hpp"

namespace annulus::telemetry {

struct WitsmlCurve {
  std::string mnemonic;
  std::string unit;
  std::optional<std::string> nullValue;  // the curve's own, else the log's
  bool dateTime = false;                 // typeLogData "date time": ISO 8601 text, not a value
};

struct WitsmlLog {
  std::string name;
  bool timeIndex = true;            // indexType "date time" / "elapsed time"; false: a depth index
  bool decreasing = false;          // rows run from the latest (deepest) to the earliest
  std::size_t indexColumn = 0;      // position of indexCurve in mnemonicList
  std::vector<WitsmlCurve> curves;  // in mnemonicList order
  std::vector<std::string> rows;    // raw `data` texts, in file order
  std::size_t logsInFile = 1;       // only the first <log> is read
  std::string truncated;            // non-empty: the XML ended early (what the parser said)
};

// Throws InputError naming the element (e.g. "logs/log[0]/logData/mnemonicList") when the file
// is not a WITSML 1.4.1.1 log. A file cut short is read up to the cut (`truncated` says where).
WitsmlLog readWitsmlLog(const std::string& path);
WitsmlLog parseWitsmlLog(const std::string& xml, const std::string& source);

struct WitsmlRow {
  Frame frame;  // every non-index curve as a channel; time from a time column
  std::optional<double> indexDepth_m;  // the depth index, SI
  std::string error;                   // non-empty: the row was malformed and is skipped
};
WitsmlRow rowToFrame(const WitsmlLog& log, const std::string& row);

// ISO 8601 date-time ("2024-03-01T10:00:00.5Z", "+01:00" offsets) -> ms since the Unix epoch.
std::optional<std::int64_t> parseIsoTime_ms(const std::string& text);

}  // namespace annulus::telemetry
