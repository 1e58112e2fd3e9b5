// Per-iteration records as CSV, JSON and SVG (core/eval/iteration_record.cpp,
// core/eval/plot_svg.cpp).
#include "core/errors.h"
#include "core/eval/iteration_record.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

using namespace bmd;

namespace {

std::vector<RecordSeries> sample(const std::string& label = "") {
  RecordSeries s;
  s.label = label;
  for (int i = 0; i < 3; ++i) {
    IterationRecord r;
    r.iteration = i;
    r.theta_deg = 10.0 - i;
    r.volume_ratio = 1.0 - 0.25 * i;
    r.self_intersections = i == 0 ? -1 : i;
    if (i == 1) r.theta_deg = kNotComputed;
    s.records.push_back(r);
  }
  return {s};
}

}  // namespace

TEST(EvalRecord, Csv) {
  EXPECT_EQ(records_csv(sample()),
            "iteration,theta_deg,ev,mean_vertex_distance,hausdorff,volume_ratio,probe_sigma,self_intersections,"
            "max_displacement,ms,estimate\n"
            "0,10,,,,1,,,,,\n"
            "1,,,,,0.75,,1,,,\n"
            "2,8,,,,0.5,,2,,,\n");
  EXPECT_EQ(records_csv(sample("sc=1e, ss=0.35e")).substr(0, 18), "setting,iteration,");
  EXPECT_NE(records_csv(sample("sc=1e, ss=0.35e")).find("\n\"sc=1e, ss=0.35e\",0,10,"), std::string::npos);
}

TEST(EvalRecord, Json) {
  auto j = nlohmann::json::parse(records_json(sample("a")));
  ASSERT_EQ(j["series"].size(), 1u);
  EXPECT_EQ(j["series"][0]["label"], "a");
  const auto& rec = j["series"][0]["records"];
  ASSERT_EQ(rec.size(), 3u);
  EXPECT_EQ(rec[0]["theta_deg"], 10.0);
  EXPECT_TRUE(rec[1]["theta_deg"].is_null());
  EXPECT_TRUE(rec[0]["self_intersections"].is_null());
  EXPECT_EQ(rec[2]["self_intersections"], 2);
}

TEST(EvalRecord, ValueByName) {
  auto s = sample();
  EXPECT_EQ(record_value(s[0].records[2], "theta_deg"), 8.0);
  EXPECT_TRUE(std::isnan(record_value(s[0].records[0], "self_intersections")));
  try {
    record_value(s[0].records[0], "beauty");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(),
                 "unknown metric 'beauty' (known: iteration, theta_deg, ev, mean_vertex_distance, hausdorff, "
                 "volume_ratio, probe_sigma, self_intersections, max_displacement, ms, estimate)");
  }
}

TEST(EvalRecord, SvgHasAxesLegendBestAndNoNaN) {
  auto s = sample("run a");
  s.push_back(sample("run b")[0]);
  PlotOptions o;
  o.metrics = {"theta_deg", "volume_ratio", "hausdorff"};  // hausdorff: nothing measured, no panel
  o.best_series = 1;
  o.best_iteration = 2;
  const std::string svg = records_svg(s, o);
  EXPECT_EQ(svg.rfind("<svg ", 0), 0u);
  EXPECT_NE(svg.find(">theta_deg</text>"), std::string::npos);
  EXPECT_NE(svg.find(">volume_ratio</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">hausdorff</text>"), std::string::npos);
  EXPECT_NE(svg.find(">iteration</text>"), std::string::npos);
  EXPECT_NE(svg.find(">run b</text>"), std::string::npos);
  EXPECT_NE(svg.find("best: 2"), std::string::npos);
  EXPECT_NE(svg.find("<circle"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
  // theta is missing at iteration 1: two pieces of line per series.
  std::size_t lines = 0;
  for (auto p = svg.find("<polyline"); p != std::string::npos; p = svg.find("<polyline", p + 1)) ++lines;
  EXPECT_EQ(lines, 2u * 2 + 2u);  // theta: 2 pieces x 2 series; volume: 1 x 2
  o.metrics = {"nonsense"};
  EXPECT_THROW(records_svg(s, o), InvalidArgument);
}
