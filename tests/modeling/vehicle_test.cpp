// Vehicle files: canonical round trip through show, and every error class with file, line, field.
#include <fstream>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/modeling/vehicle.hpp"

namespace keelson::modeling {
namespace {

TEST(Vehicle, BuiltinsRoundTripThroughShow) {
  for (const std::string& name : builtin_vehicle_names()) {
    const std::string once = vehicle_to_yaml(load_vehicle(name));
    const std::string twice = vehicle_to_yaml(parse_vehicle(once, "shown"));
    EXPECT_EQ(once, twice) << name;
    // The re-read vehicle gives the same dynamics.
    const Model a(load_vehicle(name)), b(parse_vehicle(once, "shown"));
    Eigen::VectorXd x = a.rest_state();
    if (a.velocity_index(kSurge) >= 0) x[a.velocity_index(kSurge)] = 1.0;
    const Eigen::VectorXd u = Eigen::VectorXd::Constant(a.num_inputs(), 0.01);
    EXPECT_EQ(a.derivative(x, u), b.derivative(x, u)) << name;
  }
}

TEST(Vehicle, RemusHasTheSeedInputsAndLimits) {
  const Vehicle v = load_vehicle("remus100");
  ASSERT_NE(v.find_input("delta_s"), nullptr);
  EXPECT_NEAR(v.find_input("delta_r")->max * 180 / M_PI, 13.6, 1e-12);
  EXPECT_EQ(v.find_input("n")->unit, "rpm");
  EXPECT_EQ(v.coefficients.size(), 34u);
}

const char* kMinimal = R"yaml(name: box
mass:
  m: 100
  inertia: {Ixx: 10, Iyy: 20, Izz: 20}
hydrodynamics:
  coefficients:
    Xuu: {value: -3.9, term: "u*abs(u)"}
inputs:
  delta_r: {min: -0.3, max: 0.3}
)yaml";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

void expect_error(const std::string& yaml, const std::string& fragment) {
  try {
    parse_vehicle(yaml, "box.yaml");
    FAIL() << "accepted:\n" << yaml;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Vehicle, MinimalFileParses) {
  const Vehicle v = parse_vehicle(kMinimal, "box.yaml");
  EXPECT_EQ(v.W, 100 * 9.81);
  EXPECT_EQ(v.B, v.W);
}

TEST(Vehicle, ErrorsNameFileLineAndField) {
  expect_error(replace(kMinimal, "  m: 100", "  mm: 100"), "box.yaml:3: mass.mm: unknown key");
  expect_error(replace(kMinimal, "  m: 100\n", ""), "mass.m: required field is missing");
  expect_error(replace(kMinimal, "  m: 100", "  m: .nan"), "box.yaml:3: mass.m: must be finite");
  expect_error(replace(kMinimal, "  m: 100", "  m: heavy"), "mass.m: 'heavy' is not a number");
  expect_error(replace(kMinimal, "u*abs(u)", "uu*abs(u)"),
               "box.yaml:7: hydrodynamics.coefficients.Xuu.term: unknown symbol 'uu'");
  expect_error(replace(kMinimal, "u*abs(u)", "u/0"), "division by zero");
  expect_error(replace(kMinimal, "Xuu:", "Quu:"), "must start with X, Y, Z, K, M or N");
  expect_error(replace(kMinimal, "min: -0.3", "min: 0.5"), "inputs.delta_r: min must be below max");
  expect_error(replace(kMinimal, "name: box", "name: box\nkinematics: spinor"),
               "kinematics: expected 'euler' or 'quaternion'");
  expect_error(replace(kMinimal, "name: box", "name: box\ndofs: [surge, surge]"), "listed twice");
  expect_error(replace(kMinimal, "name: box", "name: box\ndofs: [surge, twist]"),
               "unknown degree of freedom 'twist'");
  expect_error(replace(kMinimal, "Izz: 20}", "Izz: -20}"), "not positive definite");
  expect_error(replace(kMinimal, "  m: 100", "  m: [1"), "YAML syntax error");
  expect_error(replace(kMinimal, "name: box", "name: box\nadded_mass: {derivatives: {Xudot: 500}}"),
               "M_RB + M_A is not positive definite");
  expect_error(replace(kMinimal, "name: box", "name: box\nadded_mass: {derivatives: {Xfoo: 1}}"),
               "not an added-mass derivative name");
  expect_error(replace(kMinimal, "name: box", "name: box\npropellers: [{input: n, T_nn: 1}]"),
               "'n' is neither an input nor a motor speed state");
  expect_error(replace(kMinimal, "name: box", "name: box\nhydrodynamics_typo: {}"),
               "hydrodynamics_typo: unknown key");
}

// Fuzzing finding (docs/reliability.md): YAML allows a list or a mapping as a key ("? [a]",
// "{[a]: 1}"); reading it as a name threw yaml-cpp's TypedBadConversion, which the command
// reported as an internal error. Every keyed section now names the file, line and section.
TEST(Vehicle, ListOrMappingKeysAreNamedErrors) {
  const std::string key = "a key must be a plain name, not ";
  expect_error("? [name, box]\n: 1\n" + std::string(kMinimal),
               "box.yaml:1: (top level): " + key + "a list");
  expect_error("~: 1\n" + std::string(kMinimal), "box.yaml:1: (top level): " + key + "null");
  expect_error(replace(kMinimal, "  m: 100", "  m: 100\n  ? {m: 1}\n  : 2"),
               "box.yaml:4: mass: " + key + "a mapping");
  expect_error(replace(kMinimal, "    Xuu:", "    ? [Xvv]\n    : {value: 1, term: v}\n    Xuu:"),
               "box.yaml:7: hydrodynamics.coefficients: " + key + "a list");
  expect_error(replace(kMinimal, "  delta_r:", "  [x]: {min: 0, max: 1}\n  delta_r:"),
               "box.yaml:9: inputs: " + key + "a list");
  expect_error(
      replace(kMinimal, "name: box", "name: box\nadded_mass: {derivatives: {[Xudot]: -1}}"),
      "box.yaml:2: added_mass.derivatives: " + key + "a list");
}

TEST(Vehicle, LoadReportsUnknownNamesAndFiles) {
  try {
    load_vehicle("/nonexistent/sub.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("remus100"), std::string::npos) << e.what();
  }
}

TEST(Vehicle, PrimedCoefficientsScaleBySnameRule) {
  // Y'v v' with v' = v/U and force scale 1/2 rho L^2 U^2 is Y = 1/2 rho L^2 U Y'v v.
  std::string yaml = kMinimal;
  yaml =
      replace(yaml, "hydrodynamics:\n  coefficients:\n    Xuu: {value: -3.9, term: \"u*abs(u)\"}",
              "reference: {L: 2, U: total}\nhydrodynamics:\n  form: primed\n  coefficients:\n"
              "    Yv: {value: -0.3, term: \"v\"}\n    Nr: {value: -0.05, term: \"r\"}");
  const Model m(parse_vehicle(yaml, "box.yaml"));
  const Eigen::VectorXd x = m.state_vector({{"u", 3.0}, {"v", 0.4}, {"r", 0.1}});
  const auto f = m.force_breakdown(x, Eigen::VectorXd::Zero(1)).at("coefficients");
  const double U = std::hypot(3.0, 0.4), rho = 1025, L = 2;
  EXPECT_NEAR(f[1], 0.5 * rho * L * L * U * -0.3 * 0.4, 1e-9);
  // N = 1/2 rho L^3 U^2 N'r r L / U = 1/2 rho L^4 U N'r r.
  EXPECT_NEAR(f[5], 0.5 * rho * std::pow(L, 4) * U * -0.05 * 0.1, 1e-9);
}

// Issue #20: values that parse but mean nothing physically are refused by file, line and field.
TEST(Vehicle, PhysicallyMeaninglessValuesAreRefused) {
  expect_error(replace(kMinimal, "  m: 100", "  m: 100\n  W: -981"),
               "box.yaml:4: mass.W: must be > 0 (got -981)");
  expect_error(replace(kMinimal, "  m: 100", "  m: 100\n  B: -1"), "mass.B: must be >= 0");
  expect_error(replace(kMinimal, "name: box", "name: box\nconstants: {rho: 0}"),
               "box.yaml:2: constants.rho: must be > 0 (got 0)");
  expect_error(replace(kMinimal, "name: box", "name: box\nconstants: {g: -9.81}"),
               "constants.g: must be > 0 (got -9.81)");
  expect_error(replace(kMinimal, "  m: 100", "  m: 0"), "box.yaml:3: mass.m: must be > 0 (got 0)");
  expect_error(replace(kMinimal, "term: \"u*abs(u)\"}", "term: \"u*abs(u)\", standard_error: -1}"),
               "standard_error: must be >= 0");
  expect_error(replace(kMinimal, "max: 0.3}", "max: 0.3, actuator: {time_constant: 0}}"),
               "inputs.delta_r.actuator.time_constant: must be > 0");
  const std::string fin =
      "\nfins: [{input: delta_r, axis: vertical, area: 0.02, CL_alpha: 3.0, count: 2}]\n";
  expect_error(std::string(kMinimal) + replace(fin, "area: 0.02", "area: -0.02"),
               "fins[0].area: must be > 0");
  expect_error(std::string(kMinimal) + replace(fin, "count: 2", "count: 1.5"),
               "fins[0].count: must be a whole number");
  expect_error(std::string(kMinimal) + replace(fin, "count: 2", "count: 2, deflection_sign: 3"),
               "fins[0].deflection_sign: must be 1 or -1");
  const std::string prop = "\npropellers: [{input: delta_r, T_nn: 1, wake_fraction: 1.2}]\n";
  expect_error(std::string(kMinimal) + prop, "propellers[0].wake_fraction: must be in [0, 1)");
}

// "- Speed: 2 m/s" is a one-entry mapping in YAML; read as text it became "".
TEST(Vehicle, NoteThatParsesAsAMappingIsRefused) {
  expect_error(replace(kMinimal, "name: box", "name: box\nnotes:\n  - fine\n  - Speed: 2 m/s"),
               "box.yaml:4: notes: each note must be one line of text; quote a note");
  const Vehicle v =
      parse_vehicle(replace(kMinimal, "name: box", "name: box\nnotes: [\"Speed: 2 m/s\"]"), "q");
  ASSERT_EQ(v.notes.size(), 1u);
  EXPECT_EQ(v.notes[0], "Speed: 2 m/s");
}

// Duplicate keys: yaml-cpp keeps both entries, a lookup saw the first (mass.m), a loop over the
// entries the last (Xudot). Both lines are named.
TEST(Vehicle, DuplicateKeysAreRefusedWithBothLines) {
  expect_error(replace(kMinimal, "  m: 100", "  m: 100\n  m: 200"),
               "box.yaml:4: duplicate key 'm' (first given at line 3)");
  expect_error(replace(kMinimal, "name: box",
                       "name: box\nadded_mass:\n  derivatives:\n    Xudot: -1\n    Xudot: -2"),
               "box.yaml:5: duplicate key 'Xudot' (first given at line 4)");
  expect_error(std::string(kMinimal) + "name: other\n",
               "box.yaml:10: duplicate key 'name' (first given at line 1)");
}

// Units come from the closed table of units.hpp and are converted to SI on read (a shaft speed
// stays in its rps or rpm); the oracle is the exact factor pi / 180.
TEST(Vehicle, InputUnitsAreCheckedAndConverted) {
  expect_error(replace(kMinimal, "max: 0.3}", "max: 0.3, unit: furlongs}"),
               "box.yaml:9: inputs.delta_r.unit: unknown unit 'furlongs' (known: ");
  const Vehicle v = parse_vehicle(
      replace(kMinimal, "{min: -0.3, max: 0.3}",
              "{min: -13.6, max: 13.6, unit: deg, actuator: {time_constant: 0.1, rate_limit: 30}}"),
      "deg.yaml");
  const Input& in = *v.find_input("delta_r");
  EXPECT_EQ(in.unit, "rad");
  EXPECT_DOUBLE_EQ(in.max, 13.6 * M_PI / 180.0);
  EXPECT_DOUBLE_EQ(in.min, -13.6 * M_PI / 180.0);
  EXPECT_DOUBLE_EQ(in.actuator->rate_limit, 30.0 * M_PI / 180.0);
  const Vehicle rpm = parse_vehicle(
      std::string(kMinimal) + "  n: {min: -1500, max: 1500, unit: rpm}\n", "rpm.yaml");
  EXPECT_EQ(rpm.find_input("n")->unit, "rpm");
  EXPECT_EQ(rpm.find_input("n")->max, 1500.0);
}

// A vehicle the model cannot hold (more symbols than kMaxModelSymbols) names its file.
TEST(Vehicle, ModelErrorsNameTheFile) {
  std::string text = kMinimal;
  for (int k = 0; k < kMaxModelSymbols; ++k) {
    text += "  d";
    text += std::to_string(k);
    text += ": {min: -1, max: 1}\n";
  }
  const std::string path = ::testing::TempDir() + "many-inputs.yaml";
  std::ofstream(path) << text;
  try {
    load_model(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": box: too many inputs", 0), 0u) << e.what();
  }
}

TEST(Vehicle, NonUtf8TextIsRefusedWithItsLine) {
  expect_error(replace(kMinimal, "name: box", "name: box\ndescription: caf\xE9"),
               "box.yaml:2: not valid UTF-8 text");
}

}  // namespace
}  // namespace keelson::modeling
