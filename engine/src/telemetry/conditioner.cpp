#include "annulus/telemetry/conditioner.hpp"

#include <cmath>

#include "annulus/core/error.hpp"
#include "annulus/units/units.hpp"

namespace annulus::telemetry {

namespace {

// Unknown mnemonics are reported the first time a stream sends them; the set is bounded so a
// hostile stream of fresh names cannot grow it (past the bound each one is reported again).
constexpr std::size_t kMaxUnknownRemembered = 1024;

std::string rangeText(std::size_t idx, const PlausibleRange& r) {
  const auto& ch = units::channels()[idx];
  const std::string unit(ch.metricUnit);
  const auto q = ch.quantity;
  std::string out = "[";
  out += formatNumber(units::fromSI(r.lo_SI, unit, q));
  out += ", ";
  out += formatNumber(units::fromSI(r.hi_SI, unit, q));
  out += "] ";
  out += unit;
  return out;
}

}  // namespace

const char* toString(IssueReason r) {
  switch (r) {
    case IssueReason::Null:
      return "null";
    case IssueReason::Implausible:
      return "implausible";
    case IssueReason::UnknownUnit:
      return "unknown_unit";
    case IssueReason::Stale:
      return "stale";
    case IssueReason::Duplicate:
      return "duplicate";
    case IssueReason::UnknownMnemonic:
      return "unknown_mnemonic";
  }
  return "?";
}

std::size_t channelCount() { return units::channels().size(); }

std::optional<std::size_t> channelIndex(const std::string& m) {
  const auto& chs = units::channels();
  for (std::size_t i = 0; i < chs.size(); ++i)
    if (chs[i].mnemonic == m) return i;
  return std::nullopt;
}

const char* channelMnemonic(std::size_t index) {
  return units::channels().at(index).mnemonic.data();
}

Conditioner::Conditioner(ConditioningConfig config, std::size_t maxIssues)
    : config_(std::move(config)), maxIssues_(maxIssues) {
  if (channelCount() > kMaxChannels)
    throw std::logic_error("telemetry: more channels than kMaxChannels");
  for (const auto& [m, r] : config_.ranges)
    if (auto i = channelIndex(m)) ranges_[*i] = r;
  for (const auto& [from, to] : config_.aliases)
    if (auto i = channelIndex(to)) aliasIndex_[from] = *i;
}

std::optional<std::size_t> Conditioner::resolve(const std::string& m) const {
  if (auto i = channelIndex(m)) return i;
  if (auto it = aliasIndex_.find(m); it != aliasIndex_.end()) return it->second;
  return std::nullopt;
}

bool Conditioner::isNullSentinel(double v) const {
  for (double s : config_.nullValues)
    if (std::abs(v - s) <= 1e-9 * std::max(1.0, std::abs(s))) return true;
  return false;
}

void Conditioner::report(ConditionedFrame& out, ChannelIssue issue) const {
  if (out.issues.size() < maxIssues_)
    out.issues.push_back(std::move(issue));
  else
    ++out.issuesOmitted;
}

// One channel of a known mnemonic: null, unit and range checks; accepted values become fresh.
void Conditioner::accept(const RawChannel& c, std::size_t idx, ConditionedFrame& out) {
  auto issue = [&](IssueReason r, std::string detail) {
    std::optional<double> v = c.value;
    if (v && !std::isfinite(*v)) v.reset();
    report(out, {c.mnemonic, v, c.unit, r, std::move(detail)});
  };
  if (out.fresh[idx])
    return issue(IssueReason::Duplicate, "a second value in one frame; the first is used");
  if (c.sourceNull)
    return issue(IssueReason::Null, "the source's null value (or text that is not a number)");
  if (!c.value) return issue(IssueReason::Null, "empty sample");
  if (!std::isfinite(*c.value)) return issue(IssueReason::Null, "not a finite number");
  if (isNullSentinel(*c.value)) return issue(IssueReason::Null, "null sentinel");
  double si = 0.0;
  try {
    si = units::channelToSI(channelMnemonic(idx), *c.value, c.unit, c.mnemonic);
  } catch (const InputError& e) {
    return issue(IssueReason::UnknownUnit,
                 e.problems().empty() ? e.what() : e.problems()[0].message);
  }
  if (const auto& r = ranges_[idx]) {
    if (si < r->lo_SI && si >= r->lo_SI - r->deadband_SI) si = r->lo_SI;
    if (!(si >= r->lo_SI && si <= r->hi_SI))
      return issue(IssueReason::Implausible, "outside the plausible range " + rangeText(idx, *r));
  }
  out.fresh[idx] = true;
  out.value_SI[idx] = si;
  lastGood_[idx] = Good{si, out.time_unix_ms, frameCount_, false};
}

bool Conditioner::withinHold(const Good& g, const std::optional<std::int64_t>& now) const {
  if (now && g.time_unix_ms)
    return std::abs(static_cast<double>(*now - *g.time_unix_ms)) <= 1e3 * config_.holdLastGood_s;
  return frameCount_ - g.frame <= static_cast<std::uint64_t>(config_.holdLastGoodFrames);
}

// Channels without a fresh value hold their last good one within the limit; past it they are
// dropped (the base point is used) and reported stale once per lapse.
void Conditioner::fillHeld(ConditionedFrame& out) {
  for (std::size_t i = 0; i < channelCount(); ++i) {
    if (out.fresh[i] || !lastGood_[i]) continue;
    Good& g = *lastGood_[i];
    if (withinHold(g, out.time_unix_ms)) {
      out.value_SI[i] = g.value_SI;
      continue;
    }
    if (g.staleReported) continue;
    g.staleReported = true;
    const auto& ch = units::channels()[i];
    report(out, {channelMnemonic(i), units::fromSI(g.value_SI, ch.metricUnit, ch.quantity),
                 std::string(ch.metricUnit), IssueReason::Stale,
                 "no good value within the hold limit; the base point is used"});
  }
}

ConditionedFrame Conditioner::condition(const Frame& frame) {
  ConditionedFrame out;
  out.time_unix_ms = frame.time_unix_ms;
  ++frameCount_;
  for (const RawChannel& c : frame.channels) {
    if (const auto idx = resolve(c.mnemonic)) {
      accept(c, *idx, out);
      continue;
    }
    if (unknownSeen_.count(c.mnemonic)) continue;
    if (unknownSeen_.size() < kMaxUnknownRemembered) unknownSeen_.insert(c.mnemonic);
    std::optional<double> v = c.value;
    if (v && !std::isfinite(*v)) v.reset();
    report(out, {c.mnemonic, v, c.unit, IssueReason::UnknownMnemonic,
                 "not a known channel or alias; ignored (reported once per stream)"});
  }
  fillHeld(out);
  return out;
}

}  // namespace annulus::telemetry
