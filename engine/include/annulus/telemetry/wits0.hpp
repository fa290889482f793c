#pragma once
// WITS Level 0 (docs/physics.md sec. 11): packets "&&" CRLF, lines "RRII<value>" (record and item,
// two digits each), "!!" CRLF. The decoder takes bytes as they arrive (any split, partial packets
// kept across reads), skips header lines outside packets and garbage between them; the encoder
// writes advice packets back. The record/item -> mnemonic map is data (record 01 defaults).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "annulus/telemetry/frame.hpp"
#include "annulus/telemetry/pipeline.hpp"

namespace annulus::telemetry {

struct Wits0Item {
  int code = 0;       // RRII as a number: 118 = record 01 item 18
  std::string value;  // as sent
};

struct Wits0Packet {
  std::vector<Wits0Item> items;
};

class Wits0Decoder {
 public:
  // Complete packets found in what has arrived so far; the rest waits for the next call.
  std::vector<Wits0Packet> feed(std::string_view bytes);
  std::uint64_t malformedLines() const { return malformed_; }  // inside packets, not RRII<value>
  std::uint64_t skippedLines() const { return skipped_; }      // outside packets (headers, noise)

 private:
  void line(std::string_view l, std::vector<Wits0Packet>& out);
  std::string pending_;  // an unfinished line
  std::optional<Wits0Packet> open_;
  std::uint64_t malformed_ = 0, skipped_ = 0;
};

// "&&\r\n" + one "RRII<value>\r\n" per item + "!!\r\n".
std::string encodeWits0(const std::vector<Wits0Item>& items);

enum class Wits0Units { Metric, Us };

struct Wits0Channel {
  std::string mnemonic;  // canonical (annulus::units::channels())
  std::string unit;      // Energistics symbol of the EDR's unit
};
using Wits0Map = std::map<int, Wits0Channel>;  // RRII -> channel

// Record 01 (time-based): 0108 DBTM, 0110 DMEA, 0112 BPOS, 0113 ROPA, 0114 HKLA, 0116 WOBA,
// 0118 TQA, 0120 RPMA, 0121 SPPA, 0130 MFIA, in the unit set's units.
Wits0Map defaultWits0Map(Wits0Units units);
// YAML {"0118": TQA, ...}; units from the unit set. InputError naming the key otherwise.
Wits0Map wits0MapFromText(const std::string& yaml, Wits0Units units, const std::string& source);

// One packet -> a telemetry frame at `time_unix_ms` (items not in the map are left out; a value
// that is no number becomes a null sample, reported by conditioning).
Frame toFrame(const Wits0Packet& p, const Wits0Map& map, std::optional<std::int64_t> time_unix_ms);

// Advice items written back (docs/interfaces.md "WITS0 adapter", `advice.items`).
enum class AdviceField {
  PredictedTorque,
  PredictedTorqueSigma,
  FrictionEstimate,
  ResonanceRiskLevel,
  RecommendedRpm
};
std::optional<AdviceField> adviceFieldNamed(const std::string& name);
// The advice packet for one advisory: torques in the unit set's torque unit, the risk level as
// 1 low, 2 moderate, 3 high, the recommended rpm (the current one when it lies in a safe window,
// else the nearest edge of the nearest safe window). Fields without a value are left out.
std::string encodeAdvice(const Advisory& a, const std::map<int, AdviceField>& items,
                         Wits0Units units);

}  // namespace annulus::telemetry
