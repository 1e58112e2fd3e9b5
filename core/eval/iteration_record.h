// What is measured after each filter step, and its CSV, JSON and SVG forms
// (`bmd denoise --report --plot`, `bmd sweep`, the viewer's plot).
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace bmd {

inline constexpr double kNotComputed = std::numeric_limits<double>::quiet_NaN();

// One row per iteration; iteration 0 is the mesh as loaded. NaN (or -1 for the
// count) means not computed. Lengths in model units; hausdorff as a fraction
// of the reference's bounding-box diagonal.
struct IterationRecord {
  int iteration = 0;
  double theta_deg = kNotComputed;
  double ev = kNotComputed;
  // With a reference of other connectivity: the two-sided surface mean, a
  // fraction of the reference's bounding-box diagonal (as hausdorff).
  double mean_vertex_distance = kNotComputed;
  double hausdorff = kNotComputed;
  double volume_ratio = kNotComputed;  // against the reference, else against iteration 0
  double probe_sigma = kNotComputed;
  std::int64_t self_intersections = -1;
  double max_displacement = kNotComputed;
  double ms = kNotComputed;  // wall time of the step, milliseconds
  // The reference-free error estimate (reference_free.h), model units.
  double estimate = kNotComputed;
};

// The column names in order: iteration, theta_deg, ev, mean_vertex_distance,
// hausdorff, volume_ratio, probe_sigma, self_intersections, max_displacement, ms,
// estimate.
std::span<const std::string_view> record_columns();
// A record's value by column name (self_intersections as a double, NaN for
// -1). Throws InvalidArgument naming the unknown metric and the known ones.
double record_value(const IterationRecord& record, std::string_view column);

// The records of one run; `label` names the setting in a sweep (empty for one
// run).
struct RecordSeries {
  std::string label;
  std::vector<IterationRecord> records;
};

// CSV with a header row; a "setting" column first when any series has a label.
// Values not computed are empty fields. Numbers with 17 significant digits.
std::string records_csv(std::span<const RecordSeries> series);
// JSON: {"series": [{"label": ..., "records": [{"iteration": 0, ...}, ...]}]},
// values not computed are null.
std::string records_json(std::span<const RecordSeries> series);

struct PlotOptions {
  std::vector<std::string> metrics = {"theta_deg", "hausdorff"};  // one panel each; panels with no value are left out
  std::string title;
  int best_series = -1, best_iteration = -1;  // marked in every panel when >= 0
  int width = 640, panel_height = 220;          // pixels
  int max_legend_entries = 12;
};

// A small SVG chart: per metric a panel with axes, ticks, labels, a line per
// series and a legend; the best iteration marked. Non-finite values are left
// out of the lines (a gap), never written. Throws InvalidArgument for an
// unknown metric.
std::string records_svg(std::span<const RecordSeries> series, const PlotOptions& options = {});

}  // namespace bmd
