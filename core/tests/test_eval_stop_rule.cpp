// The stop rule over per-iteration records (core/eval/stop_rule.cpp).
#include "core/errors.h"
#include "core/eval/stop_rule.h"

#include <gtest/gtest.h>

using namespace bmd;

namespace {

std::vector<IterationRecord> thetas(std::initializer_list<double> t) {
  std::vector<IterationRecord> r;
  for (double x : t) {
    IterationRecord rec;
    rec.iteration = static_cast<int>(r.size());
    rec.theta_deg = x;
    r.push_back(rec);
  }
  return r;
}

}  // namespace

TEST(EvalStopRule, ThetaPastMinimum) {
  StopRule rule;
  rule.theta_past_minimum = true;
  // Fandisk0.3's theta with the paper's pick: 19.6 (1) -> 12.5 (2) -> 9.6 (3) -> 11.5 (4).
  auto r = thetas({28.4, 19.6, 12.5, 9.6});
  EXPECT_FALSE(should_stop(rule, r));
  r = thetas({28.4, 19.6, 12.5, 9.6, 11.5});
  auto why = should_stop(rule, r);
  ASSERT_TRUE(why);
  EXPECT_EQ(why->stopped_at, 4);
  EXPECT_EQ(why->keep_iteration, 3);
  EXPECT_EQ(why->text, "stopped after iteration 4: theta rose from 9.6 to 11.5 degrees (best: iteration 3)");
}

TEST(EvalStopRule, SelfIntersectionsAboveTheFewest) {
  StopRule rule;
  rule.on_self_intersections = true;
  std::vector<IterationRecord> r(4);
  const std::int64_t counts[] = {5, 0, 0, 3};
  for (int i = 0; i < 4; ++i) r[i].iteration = i, r[i].self_intersections = counts[i];
  EXPECT_FALSE(should_stop(rule, std::span(r).first(3)));  // noise's 5 falling to 0 is no cue
  auto why = should_stop(rule, r);
  ASSERT_TRUE(why);
  EXPECT_EQ(why->keep_iteration, 2);
  EXPECT_EQ(why->text, "stopped after iteration 3: 3 self-intersecting face pairs (fewest: 0 at iteration 1)");
}

TEST(EvalStopRule, ProbeStopsFalling) {
  StopRule rule;
  rule.probe_relative_change = 0.05;
  std::vector<IterationRecord> r(3);
  const double p[] = {1.0, 0.5, 0.48};
  for (int i = 0; i < 3; ++i) r[i].iteration = i, r[i].probe_sigma = p[i];
  EXPECT_FALSE(should_stop(rule, std::span(r).first(2)));  // fell by 50 %
  auto why = should_stop(rule, r);                          // fell by 4 %
  ASSERT_TRUE(why);
  EXPECT_EQ(why->keep_iteration, 2);
  EXPECT_EQ(why->text, "stopped after iteration 2: the noise probe fell by 4 % (from 0.5 to 0.48), less than 5 %");
}

TEST(EvalStopRule, NotComputedNeverStops) {
  StopRule rule;
  rule.theta_past_minimum = rule.on_self_intersections = true;
  rule.probe_relative_change = 0.1;
  std::vector<IterationRecord> r(5);
  for (int i = 0; i < 5; ++i) r[i].iteration = i;
  EXPECT_FALSE(should_stop(rule, r));
}

TEST(EvalStopRule, Parse) {
  auto r = parse_stop_rule("self-intersections, theta,probe:0.05");
  EXPECT_TRUE(r.on_self_intersections);
  EXPECT_TRUE(r.theta_past_minimum);
  EXPECT_EQ(r.probe_relative_change, 0.05);
  try {
    parse_stop_rule("theta,sometimes");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "--stop-when: unknown rule 'sometimes' (known: self-intersections, theta, estimate[:STEPS], probe:FRACTION)");
  }
  try {
    parse_stop_rule("probe:2");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "--stop-when: 'probe:2': the probe's relative change must be a number in (0, 1), e.g. probe:0.05");
  }
}
