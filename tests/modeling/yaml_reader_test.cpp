// The one YAML reader (keelson/modeling/yaml_reader.hpp): its typed reads, and its one error
// format "FILE:LINE: FIELD: what" as every file kind of modeling/ reports it.
#include "keelson/modeling/yaml_reader.hpp"

#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "keelson/modeling/guidance.hpp"
#include "keelson/modeling/navigation.hpp"
#include "keelson/modeling/rao.hpp"
#include "keelson/modeling/vehicle.hpp"

namespace {

using keelson::InputError;
using keelson::modeling::load_yaml;
using keelson::modeling::Range;
using keelson::modeling::YamlError;
using keelson::modeling::YamlReader;

// The message of what `f` throws as a YamlError ("" if it throws nothing).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    EXPECT_NE(dynamic_cast<const YamlError*>(&e), nullptr) << e.what();
    return e.what();
  }
  return "";
}

// spec.yaml, lines 1-6.
const char* kText = R"yaml(mass: 3
name: [a, b]
limit: .inf
count: 2.5
flags: {on: true, off: maybe}
ten: ten
)yaml";

class YamlReaderTest : public ::testing::Test {
 protected:
  YAML::Node root = load_yaml(kText, "spec.yaml");
  YamlReader r{"spec.yaml"};
};

TEST_F(YamlReaderTest, NamesFileLineAndFieldOfEveryFailure) {
  EXPECT_EQ(error_of([&] { r.number(root["name"], "name"); }),
            "spec.yaml:2: name: expected a number");
  EXPECT_EQ(error_of([&] { r.number(root["limit"], "limit"); }),
            "spec.yaml:3: limit: must be finite, got '.inf'");
  EXPECT_EQ(error_of([&] { r.number(root["ten"], "ten"); }),
            "spec.yaml:6: ten: 'ten' is not a number");
  EXPECT_EQ(error_of([&] { r.number(root["mass"], "mass", Range::at_least(5.0)); }),
            "spec.yaml:1: mass: must be >= 5 (got 3)");
  EXPECT_EQ(error_of([&] { r.integer(root["count"], "count", 0, 10); }),
            "spec.yaml:4: count: must be a whole number (got 2.5)");
  EXPECT_EQ(error_of([&] { r.integer(root["mass"], "mass", 0, 2); }),
            "spec.yaml:1: mass: must be in [0, 2] (got 3)");
  EXPECT_EQ(error_of([&] { r.flag(root["flags"], "off", "flags", true); }),
            "spec.yaml:5: flags.off: expected true or false");
  EXPECT_EQ(error_of([&] { r.text(root["name"], "name"); }),
            "spec.yaml:2: name: expected a text value");
  EXPECT_EQ(error_of([&] { r.names(root["mass"], "mass"); }),
            "spec.yaml:1: mass: expected a list of names, e.g. [z, theta]");
  EXPECT_EQ(error_of([&] { r.check_keys(root["flags"], "flags", {"on"}); }),
            "spec.yaml:5: flags.off: unknown key 'off' (allowed: on)");
  EXPECT_EQ(error_of([&] { r.check_keys(root["mass"], "mass", {}); }),
            "spec.yaml:1: mass: expected a mapping (key: value)");
}

TEST_F(YamlReaderTest, AnAbsentKeyHasNoLineButItsParentMay) {
  // The absent node has no position; the required-key form names the parent mapping's line.
  EXPECT_EQ(error_of([&] { r.number(root["speed"], "speed"); }),
            "spec.yaml: speed: required field is missing");
  EXPECT_EQ(error_of([&] { r.number(root["flags"], "speed", "flags"); }),
            "spec.yaml:5: flags.speed: required field is missing");
  EXPECT_EQ(error_of([&] { r.numbers(root["flags"], "x", "flags"); }),
            "spec.yaml:5: flags.x: required field is missing");
}

TEST_F(YamlReaderTest, ReadsValuesAndFallbacks) {
  EXPECT_EQ(r.number(root["mass"], "mass", Range::positive()), 3.0);
  EXPECT_EQ(r.number(root, "absent", "", 7.5), 7.5);
  EXPECT_EQ(r.integer(root, "mass", "", 0, 0, 10), 3);
  EXPECT_EQ(r.integer(root, "absent", "", 4, 0, 10), 4);
  EXPECT_TRUE(r.flag(root["flags"], "on", "flags", false));
  EXPECT_FALSE(r.flag(root, "absent", "", false));
  EXPECT_EQ(r.names(root["name"], "name"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(r.text(root, "absent", "", std::string("fallback")), "fallback");
  EXPECT_EQ(YamlReader::join("", "a"), "a");
  EXPECT_EQ(YamlReader::join("a", "b"), "a.b");
  EXPECT_EQ(YamlReader::index("a", 2), "a[2]");
}

TEST_F(YamlReaderTest, ItsErrorsAreInputErrorsThatNameTheirPlace) {
  EXPECT_THROW(r.number(root["ten"], "ten"), InputError);
  EXPECT_EQ(r.where(root["ten"], "ten"), "spec.yaml:6: ten: ");
  EXPECT_EQ(r.where(root["ten"], ""), "spec.yaml:6: ");
  EXPECT_EQ(r.where_line(0, "x"), "spec.yaml: x: ");
}

// The place is also kept as data (YamlError::origin, line, field: the Python module's attributes),
// equal to what the message says: a field error, an absent key (no line), a syntax error and a
// duplicate key of load_yaml (a line, no field).
TEST_F(YamlReaderTest, KeepsTheFileLineAndFieldApart) {
  const auto place = [](auto&& f) {
    try {
      f();
    } catch (const YamlError& e) {
      return e.origin() + "|" + std::to_string(e.line()) + "|" + e.field();
    }
    return std::string("no YamlError");
  };
  EXPECT_EQ(place([&] { r.number(root["ten"], "ten"); }), "spec.yaml|6|ten");
  EXPECT_EQ(place([&] { r.number(root["flags"], "speed", "flags"); }), "spec.yaml|5|flags.speed");
  EXPECT_EQ(place([&] { r.number(root["speed"], "speed"); }), "spec.yaml|0|speed");
  EXPECT_EQ(place([] { load_yaml("a: 1\nb: [2\n", "bad.yaml"); }).substr(0, 9), "bad.yaml|");
  EXPECT_EQ(place([] { load_yaml("a: 1\nb: 2\na: 3\n", "dup.yaml"); }), "dup.yaml|3|");
}

// The same bad number in each kind of file modeling/ reads gives the same form of message.
TEST(YamlReaderFormat, EveryModelingFileKindReportsTheOneForm) {
  const std::regex form(
      R"(^(v|s|r|n)\.yaml:\d+: [A-Za-z_][A-Za-z_0-9.\[\]]*: 'x' is not a number$)");
  const std::string vehicle = error_of([] {
    keelson::modeling::parse_vehicle(
        "name: box\nmass:\n  m: x\n  inertia: {Ixx: 1, Iyy: 1, Izz: 1}\n", "v.yaml");
  });
  const std::string scenario = error_of([] {
    keelson::modeling::guidance::parse_scenario("name: s\nspeed: 1.5\nduration: x\n", "s.yaml");
  });
  const std::string rao = error_of(
      [] { keelson::modeling::waves::parse_rao_table("name: r\nspeeds: [x]\n", "r.yaml"); });
  const std::string sensors = error_of([] {
    keelson::modeling::navigation::parse_sensor_config(
        "origin: {latitude_deg: x, longitude_deg: 0}\nsensors: []\n", "n.yaml");
  });
  for (const std::string& m : {vehicle, scenario, rao, sensors})
    EXPECT_TRUE(std::regex_match(m, form)) << m;
  EXPECT_EQ(vehicle, "v.yaml:3: mass.m: 'x' is not a number");
  EXPECT_EQ(scenario, "s.yaml:3: duration: 'x' is not a number");
  EXPECT_EQ(rao, "r.yaml:2: speeds[0]: 'x' is not a number");
  EXPECT_EQ(sensors, "n.yaml:1: origin.latitude_deg: 'x' is not a number");
}

}  // namespace
