#include "core/eval/stop_rule.h"

#include "core/errors.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace bmd {
namespace {

std::string num(double x, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string trim(const std::string& s) {
  auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

}  // namespace

std::optional<StopReason> should_stop(const StopRule& rule, std::span<const IterationRecord> records) {
  if (records.size() < 2) return std::nullopt;
  const IterationRecord& last = records.back();
  const IterationRecord& prev = records[records.size() - 2];
  const std::string after = "stopped after iteration " + std::to_string(last.iteration) + ": ";

  if (rule.on_self_intersections && last.self_intersections >= 0) {
    std::int64_t fewest = std::numeric_limits<std::int64_t>::max();
    int at = -1;
    for (std::size_t i = 0; i + 1 < records.size(); ++i)
      if (records[i].self_intersections >= 0 && records[i].self_intersections < fewest)
        fewest = records[i].self_intersections, at = records[i].iteration;
    if (at >= 0 && last.self_intersections > fewest)
      return StopReason{last.iteration, prev.iteration,
                        after + std::to_string(last.self_intersections) + " self-intersecting face pairs (fewest: " +
                            std::to_string(fewest) + " at iteration " + std::to_string(at) + ")"};
  }
  if (rule.theta_past_minimum && std::isfinite(last.theta_deg) && std::isfinite(prev.theta_deg) &&
      last.theta_deg > prev.theta_deg) {
    return StopReason{last.iteration, prev.iteration,
                      after + "theta rose from " + num(prev.theta_deg) + " to " + num(last.theta_deg) +
                          " degrees (best: iteration " + std::to_string(prev.iteration) + ")"};
  }
  if (rule.estimate_patience > 0 && std::isfinite(last.estimate)) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < records.size(); ++i)
      if (std::isfinite(records[i].estimate) && !(records[i].estimate >= records[best].estimate)) best = i;
    if (int(records.size() - 1 - best) >= rule.estimate_patience)
      return StopReason{last.iteration, records[best].iteration,
                        after + "the error estimate rose from " + num(records[best].estimate, 4) + " to " +
                            num(last.estimate, 4) + " over " + std::to_string(records.size() - 1 - best) +
                            " steps (best: iteration " + std::to_string(records[best].iteration) + ")"};
  }
  if (rule.probe_relative_change > 0 && std::isfinite(last.probe_sigma) && std::isfinite(prev.probe_sigma) &&
      prev.probe_sigma > 0) {
    const double fall = (prev.probe_sigma - last.probe_sigma) / prev.probe_sigma;
    // The iteration where the probe is lowest, not the one where it fired.
    std::size_t lowest = records.size() - 1;
    for (std::size_t i = 0; i < records.size(); ++i)
      if (std::isfinite(records[i].probe_sigma) && records[i].probe_sigma < records[lowest].probe_sigma) lowest = i;
    if (fall < rule.probe_relative_change)
      return StopReason{last.iteration, records[lowest].iteration,
                        after + "the noise probe fell by " + num(100 * fall, 2) + " % (from " + num(prev.probe_sigma) +
                            " to " + num(last.probe_sigma) + "), less than " + num(100 * rule.probe_relative_change, 3) +
                            " %"};
  }
  return std::nullopt;
}

StopRule parse_stop_rule(const std::string& text) {
  StopRule rule;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t comma = text.find(',', pos);
    const std::string item = trim(text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
    if (item == "self-intersections") {
      rule.on_self_intersections = true;
    } else if (item == "theta") {
      rule.theta_past_minimum = true;
    } else if (item == "estimate") {
      rule.estimate_patience = 2;
    } else if (item.rfind("estimate:", 0) == 0) {
      const std::string v = item.substr(9);
      int x = 0;
      auto r = std::from_chars(v.data(), v.data() + v.size(), x);
      if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size() || x < 1 || x > 1000)
        throw InvalidArgument("--stop-when: '" + item + "': the patience must be a whole number of steps in [1, 1000], e.g. estimate:2");
      rule.estimate_patience = x;
    } else if (item.rfind("probe:", 0) == 0) {
      const std::string v = item.substr(6);
      double x = 0;
      auto r = std::from_chars(v.data(), v.data() + v.size(), x);
      if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size() || !(x > 0) || !(x < 1))
        throw InvalidArgument("--stop-when: '" + item + "': the probe's relative change must be a number in (0, 1), e.g. probe:0.05");
      rule.probe_relative_change = x;
    } else {
      throw InvalidArgument("--stop-when: unknown rule '" + item +
                            "' (known: self-intersections, theta, estimate[:STEPS], probe:FRACTION)");
    }
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return rule;
}

}  // namespace bmd
