// The checked YAML loader and the unit table (issue #20, input limits): alias expansion counted
// exactly, duplicate keys with both lines, UTF-8, number ranges, exact unit factors.
#include <string>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/common/input_text.hpp"
#include "keelson/modeling/units.hpp"
#include "keelson/modeling/yaml_input.hpp"
#include "support/hostile_inputs.hpp"

namespace keelson::modeling {
namespace {

std::string error_of(const std::string& text, const YamlLimits& limits = {}) {
  try {
    load_yaml(text, "t.yaml", limits);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

bool has(const std::string& text, const std::string& fragment) {
  return text.find(fragment) != std::string::npos;
}

using keelson::testing::alias_bomb;

// The count is exact: the root mapping (1), key a (1), its list (1) with 2 items, key b (1), its
// list (1) with two aliases of 3 nodes each: 13 nodes.
TEST(YamlInput, AliasesCountTheirExpandedSize) {
  const std::string text = "a: &x [1, 2]\nb: [*x, *x]\n";
  EXPECT_EQ(error_of(text, {.max_nodes = 13}), "(accepted)");
  const std::string refused = error_of(text, {.max_nodes = 12});
  EXPECT_TRUE(has(refused, "t.yaml:2: the document expands to more than 12 YAML nodes")) << refused;
}

// Nine levels expand to 10^9 nodes: refused by the count, without building or walking them.
TEST(YamlInput, AliasBombIsRefusedByCount) {
  const std::string text = alias_bomb(9);
  EXPECT_LT(text.size(), 700u);
  const std::string e = error_of(text);
  EXPECT_TRUE(has(e, "expands to more than 1000000 YAML nodes")) << e;
  // Two levels (about 1250 nodes) are an ordinary document.
  EXPECT_EQ(error_of(alias_bomb(2)), "(accepted)");
}

TEST(YamlInput, DuplicateKeysNameBothLines) {
  EXPECT_TRUE(has(error_of("a: 1\nb:\n  c: 2\n  c: 3\n"),
                  "t.yaml:4: duplicate key 'c' (first given at line 3)"));
  EXPECT_TRUE(has(error_of("x: {k: 1, k: 2}\n"), "t.yaml:1: duplicate key 'k'"));
  // The same key in two mappings, or a value equal to a key, is not a duplicate.
  EXPECT_EQ(error_of("a: {k: 1}\nb: {k: 1}\nc: a\n"), "(accepted)");
  // A key through an anchor is checked where the mapping is written, once.
  EXPECT_EQ(error_of("a: &m {k: 1}\nb: *m\nc: *m\n"), "(accepted)");
}

TEST(YamlInput, NonUtf8AndOversizedTextAreRefused) {
  EXPECT_TRUE(has(error_of("a: 1\nname: \xC3\x28\n"), "t.yaml:2: not valid UTF-8 text"));
  EXPECT_TRUE(has(error_of("a: \xED\xA0\x80\n"), "not valid UTF-8"));  // a UTF-16 surrogate
  EXPECT_EQ(error_of("name: caf\xC3\xA9\n"), "(accepted)");
  EXPECT_TRUE(has(error_of("a: 12345\n", {.max_bytes = 4}), "more than the 4"));
  EXPECT_TRUE(has(error_of("a: [1\n"), "t.yaml:2: YAML syntax error"));
  // Nesting deeper than yaml-cpp's guard (2000 levels) is a syntax error, not a stack overflow.
  EXPECT_TRUE(has(error_of("a: " + std::string(100'000, '[')), "t.yaml:1: YAML syntax error"));
}

TEST(YamlInput, RangesDescribeTheViolation) {
  EXPECT_EQ(range_violation(-3, Range::positive()), "must be > 0 (got -3)");
  EXPECT_EQ(range_violation(0, Range::positive()), "must be > 0 (got 0)");
  EXPECT_EQ(range_violation(0, Range::non_negative()), std::nullopt);
  EXPECT_EQ(range_violation(1, Range::from_below(0, 1)), "must be in [0, 1) (got 1)");
  EXPECT_EQ(range_violation(0.5, Range::from_below(0, 1)), std::nullopt);
  EXPECT_NE(range_violation(kUnbounded, Range::any()), std::nullopt);
  EXPECT_EQ(scalar_number(YAML::Load("2.5e3")), 2500.0);
  EXPECT_EQ(scalar_number(YAML::Load("inf")), std::nullopt);
  EXPECT_EQ(scalar_number(YAML::Load("12 kg")), std::nullopt);
}

TEST(YamlInput, EchoedValuesAreBounded) {
  const std::string huge(50'000'000, 'z');
  const std::string e = echo(huge);
  EXPECT_LT(e.size(), 120u);
  EXPECT_TRUE(has(e, "(50000000 bytes)"));
  EXPECT_EQ(echo("a\nb"), "a?b");
  EXPECT_LT(bounded_message(huge).size(), kMaxMessageChars + 40);
}

// Exact factors: 1 knot = 1852 m / 3600 s, 1 rev = 2 pi rad, 1 min = 60 s, 1 deg = pi / 180.
TEST(Units, ConversionFactorsAreExact) {
  auto f = [](const char* from, const char* to) {
    return conversion_factor(unit_named(from, ""), unit_named(to, ""), "");
  };
  EXPECT_EQ(f("knots", "m/s"), 1852.0 / 3600.0);
  EXPECT_EQ(f("rpm", "rps"), 1.0 / 60.0);
  EXPECT_EQ(f("rps", "rpm"), 60.0);
  EXPECT_DOUBLE_EQ(f("deg", "rad"), M_PI / 180.0);
  EXPECT_DOUBLE_EQ(f("rps", "rad/s"), 2.0 * M_PI);
  EXPECT_DOUBLE_EQ(f("rpm", "rad/s"), 2.0 * M_PI / 60.0);
  EXPECT_DOUBLE_EQ(f("rad", "deg"), 180.0 / M_PI);
  EXPECT_EQ(f("kN m", "N m"), 1000.0);
  EXPECT_EQ(f("km/h", "m/s"), 1000.0 / 3600.0);
  EXPECT_EQ(f("ms", "s"), 1e-3);
}

TEST(Units, UnknownAndMismatchedUnitsAreRefused) {
  try {
    unit_named("furlongs", "spec.yaml:3: data[0].columns.u.unit");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(has(e.what(), "spec.yaml:3: data[0].columns.u.unit: unknown unit 'furlongs'"));
  }
  try {
    conversion_factor(unit_named("rpm", ""), unit_named("rad", ""), "delta_r");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(has(e.what(), "unit 'rpm' is angular rate, but this value is angle"));
  }
  EXPECT_EQ(si_unit(*signal_quantity("psi")).name, std::string("rad"));
  EXPECT_EQ(si_unit(*signal_quantity("N")).name, std::string("N m"));
  EXPECT_EQ(signal_quantity("delta_r"), nullptr);
}

}  // namespace
}  // namespace keelson::modeling
