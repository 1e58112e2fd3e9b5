#include "core/eval/iteration_record.h"

#include "core/errors.h"

#include <nlohmann/json.hpp>

#include <array>
#include <charconv>
#include <cmath>

namespace bmd {
namespace {

constexpr std::array<std::string_view, 11> kColumns = {
    "iteration", "theta_deg", "ev", "mean_vertex_distance", "hausdorff", "volume_ratio",
    "probe_sigma", "self_intersections", "max_displacement", "ms", "estimate"};

// Shortest decimal that reads back to the same double.
std::string number(double x) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

bool any_label(std::span<const RecordSeries> series) {
  for (const auto& s : series)
    if (!s.label.empty()) return true;
  return false;
}

}  // namespace

std::span<const std::string_view> record_columns() { return kColumns; }

double record_value(const IterationRecord& r, std::string_view column) {
  if (column == "iteration") return r.iteration;
  if (column == "theta_deg") return r.theta_deg;
  if (column == "ev") return r.ev;
  if (column == "mean_vertex_distance") return r.mean_vertex_distance;
  if (column == "hausdorff") return r.hausdorff;
  if (column == "volume_ratio") return r.volume_ratio;
  if (column == "probe_sigma") return r.probe_sigma;
  if (column == "self_intersections")
    return r.self_intersections < 0 ? std::nan("") : static_cast<double>(r.self_intersections);
  if (column == "max_displacement") return r.max_displacement;
  if (column == "ms") return r.ms;
  if (column == "estimate") return r.estimate;
  std::string known;
  for (auto c : kColumns) {
    if (!known.empty()) known += ", ";
    known += c;
  }
  throw InvalidArgument("unknown metric '" + std::string(column) + "' (known: " + known + ")");
}

std::string records_csv(std::span<const RecordSeries> series) {
  const bool labelled = any_label(series);
  std::string out = labelled ? "setting," : "";
  for (std::size_t i = 0; i < kColumns.size(); ++i) {
    if (i) out += ",";
    out += kColumns[i];
  }
  out += "\n";
  for (const auto& s : series) {
    for (const auto& r : s.records) {
      if (labelled) out += csv_field(s.label) + ",";
      for (std::size_t i = 0; i < kColumns.size(); ++i) {
        if (i) out += ",";
        if (kColumns[i] == "iteration") {
          out += std::to_string(r.iteration);
        } else if (kColumns[i] == "self_intersections") {
          if (r.self_intersections >= 0) out += std::to_string(r.self_intersections);
        } else {
          double v = record_value(r, kColumns[i]);
          if (std::isfinite(v)) out += number(v);
        }
      }
      out += "\n";
    }
  }
  return out;
}

std::string records_json(std::span<const RecordSeries> series) {
  nlohmann::ordered_json all = nlohmann::ordered_json::array();
  for (const auto& s : series) {
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (const auto& r : s.records) {
      nlohmann::ordered_json row;
      for (auto c : kColumns) {
        const std::string key(c);
        if (c == "iteration") {
          row[key] = r.iteration;
        } else if (c == "self_intersections") {
          row[key] = r.self_intersections >= 0 ? nlohmann::ordered_json(r.self_intersections) : nullptr;
        } else {
          double v = record_value(r, c);
          row[key] = std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr;
        }
      }
      rows.push_back(std::move(row));
    }
    all.push_back({{"label", s.label}, {"records", std::move(rows)}});
  }
  return nlohmann::ordered_json{{"series", std::move(all)}}.dump(2) + "\n";
}

}  // namespace bmd
