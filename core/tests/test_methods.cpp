// The method registry (core/methods.h): every method's defaults are valid,
// every option round-trips through the option string, and every stepper
// steps on 1 and 2 threads alike.
#include "core/filter/bilateral.h"
#include "core/errors.h"
#include "core/methods/methods.h"
#include "core/mesh.h"
#include "core/smoothing/smoothing.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace bmd;

namespace {

// A valid value other than the default, for the round trips.
double other_value(const MethodOption& o) {
  switch (o.type) {
    case OptionType::Flag: return 1;
    case OptionType::Choice: return 1;
    case OptionType::Count: return std::isnan(o.default_value) ? o.min + 1 : o.default_value + 1;
    case OptionType::Real: {
      if (std::isnan(o.default_value)) return 0.75;
      const double v = o.default_value * 0.8;
      return o.valid(v) ? v : (o.default_value + o.min) / 2;
    }
  }
  return 0;
}

}  // namespace

TEST(Methods, RegistryNamesAreUniqueAndTheBilateralFilterComesFirst) {
  ASSERT_FALSE(methods().empty());
  EXPECT_EQ(methods()[0].name, "bilateral");
  std::set<std::string> names;
  for (const auto& m : methods()) {
    EXPECT_TRUE(names.insert(m.name).second) << m.name;
    EXPECT_FALSE(m.label.empty()) << m.name;
    EXPECT_FALSE(m.citation.empty()) << m.name;
    EXPECT_GE(m.default_iterations, 1) << m.name;
    EXPECT_TRUE(m.make && m.describe && m.check && m.uses_mean_edges) << m.name;
    std::set<std::string> keys;
    for (const auto& o : m.options) {
      EXPECT_TRUE(keys.insert(o.key).second) << m.name << " --" << o.key;
      EXPECT_FALSE(o.help.empty()) << m.name << " --" << o.key;
    }
    if (!m.pick_radius_option.empty()) {
      ASSERT_NE(m.find(m.pick_radius_option), nullptr) << m.name;
      EXPECT_EQ(m.find(m.pick_radius_option)->unit, OptionUnit::MeanEdges) << m.name;
    }
  }
  EXPECT_EQ(find_method("bogus"), nullptr);
  try {
    (void)method("bogus");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "unknown method 'bogus' (one of " + method_names_text() + ")");
  }
}

TEST(Methods, EveryDefaultIsValidAndEveryMethodStepsOnOneAndTwoThreads) {
  const Mesh noisy = test::noisy(test::icosphere(3), 0.2);
  for (const auto& m : methods()) {
    const MethodSettings s(m);
    for (const auto& o : m.options)
      EXPECT_TRUE(std::isnan(o.default_value) || o.valid(o.default_value)) << m.name << " --" << o.key;
    EXPECT_NO_THROW(m.check(s)) << m.name;
    EXPECT_FALSE(m.describe(s, mean_edge_length(noisy)).empty()) << m.name;
    Mesh a = noisy, b = noisy;
    auto sa = m.make(a, s, {});
    auto sb = m.make(b, s, {});
    for (int i = 0; i < 2; ++i) {
      const MethodStepStats st = sa->step(a, {}, true, 1);
      sb->step(b, {}, true, 2);
      EXPECT_GT(st.vertices_moved, 0u) << m.name;
      EXPECT_GT(st.max_displacement, 0) << m.name;
    }
    EXPECT_EQ(positions_hash(a), positions_hash(b)) << m.name;
    EXPECT_NE(positions_hash(a), positions_hash(noisy)) << m.name;
  }
}

TEST(Methods, EveryOptionRoundTripsThroughTheOptionString) {
  for (const auto& m : methods())
    for (const auto& o : m.options) {
      MethodSettings s(m);
      const double v = other_value(o);
      ASSERT_TRUE(o.valid(v)) << m.name << " --" << o.key << " " << v;
      s.set(o.key, v);
      const std::string text = options_string(s);
      EXPECT_EQ(text, o.key + "=" + s.text(o.key)) << m.name;
      MethodSettings back(m);
      apply_options(back, text);
      EXPECT_TRUE(back == s) << m.name << ": " << text;
      EXPECT_EQ(back.get(o.key), v) << m.name << ": " << text;
      // The command-line words name the same option.
      const std::string words = command_options(s, false);
      EXPECT_EQ(words, o.type == OptionType::Flag ? " --" + o.key : " --" + o.key + " " + s.text(o.key)) << m.name;
    }
}

TEST(Methods, BadValuesAreRefusedNamingTheKey) {
  MethodSettings s(method("taubin"));
  auto message = [&](const std::string& options) {
    try {
      apply_options(s, options);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("lambda=2"), "'lambda' must be in (0, 1] (got 2)");
  EXPECT_EQ(message("lambda=x"), "'lambda': 'x' is not a number");
  EXPECT_EQ(message("lambda="), "'lambda': '' is not a number");
  EXPECT_EQ(message("lambda=1e400"), "'lambda': '1e400' is not a finite number");
  EXPECT_EQ(message("lambda=nan"), "'lambda': 'nan' is not a number");
  // A subnormal is a number (std::stod would throw on it): then it is range-checked.
  EXPECT_EQ(message("lambda=1e-320"), "no error");
  EXPECT_EQ(message("sigma-f-edges=1"), "'sigma-f-edges' is not an option of --method taubin");
  EXPECT_EQ(message("lambda"), "'lambda': expected key=value");
  MethodSettings i(method("implicit"));
  try {
    apply_options(i, "operator=spline");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "'operator' is one of cotan, umbrella, not 'spline'");
  }
  // A dependent range is the method's check: mu against lambda.
  MethodSettings t(method("taubin"));
  apply_options(t, "lambda=0.6");
  EXPECT_THROW(method("taubin").check(t), InvalidArgument);
  EXPECT_THROW(method("taubin").make(test::icosphere(1), t, {}), InvalidArgument);
}

TEST(Methods, TheMethodsStepperEqualsItsOneCallFunction) {
  // The registry adds no arithmetic: Taubin through it is taubin_denoise.
  const Mesh noisy = test::noisy(test::icosphere(3), 0.2);
  Mesh a = noisy;
  const auto& m = method("taubin");
  auto st = m.make(a, MethodSettings(m), {});
  for (int i = 0; i < m.default_iterations; ++i) st->step(a, {}, true, 0);
  EXPECT_EQ(m.default_iterations, 10);
  Mesh b = noisy;
  taubin_denoise(b, {}, 10);
  EXPECT_EQ(positions_hash(a), positions_hash(b));
  EXPECT_NE(positions_hash(a), positions_hash(noisy));
}

// A radius in mean edges beside sigmas in model units is still measured
// against the mesh's mean edge; and a length set one way unsets the other.
TEST(Methods, BilateralRhoInMeanEdgesBesideModelUnitSigmas) {
  const Mesh noisy = test::noisy(test::icosphere(3), 0.2);
  const double e = mean_edge_length(noisy);
  const auto& m = method("bilateral");
  MethodSettings s(m);
  apply_options(s, "sigma-c=" + std::to_string(e) + ",sigma-s=" + std::to_string(0.3 * e) + ",rho-edges=1.5");
  EXPECT_TRUE(m.uses_mean_edges(s));
  Mesh a = noisy, b = noisy;
  m.make(a, s, {})->step(a, {}, false, 1);
  BilateralParams p;
  p.sigma_c = s.get("sigma-c");
  p.sigma_s = s.get("sigma-s");
  p.rho = 1.5 * e;
  BilateralFilter(b).step(b, p);
  EXPECT_EQ(positions_hash(a), positions_hash(b));
  apply_options(s, "rho=0.5");
  EXPECT_FALSE(s.is_set("rho-edges"));
  EXPECT_FALSE(m.uses_mean_edges(s));
}

// A search grid is every combination, the first option slowest, the rest at
// their defaults.
TEST(Methods, SettingsGridIsTheProductInOrder) {
  const auto& m = method("normal-bilateral");
  const auto grid = settings_grid(m, {{"sigma-normal", {0.3, 0.5}}, {"normal-iterations", {5, 20, 40}}});
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_EQ(options_string(grid[0]), "sigma-normal=0.29999999999999999,normal-iterations=5");
  EXPECT_EQ(grid[2].get("normal-iterations"), 40);
  EXPECT_EQ(grid[3].get("sigma-normal"), 0.5);
  EXPECT_EQ(grid[5].get("vertex-iterations"), 10);  // untouched: its default
  ASSERT_EQ(settings_grid(m, {}).size(), 1u);
  EXPECT_TRUE(settings_grid(m, {})[0] == MethodSettings(m));
  // Every method is searched by --auto but L0, which SURE misranked (l0.cpp).
  for (const auto& info : methods()) {
    if (info.name == "l0") continue;
    EXPECT_TRUE(info.search_grid && !info.search_grid(info, 0.2).empty()) << info.name;
  }
  EXPECT_FALSE(method("l0").search_grid);
}
