// JSON forms of LTI models: exact round trips, every accepted form, and each error message.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/lti_json.hpp"
#include "test_systems.hpp"

namespace keelson::lti {
namespace {

using nlohmann::json;
using testing::expect_error_containing;

TEST(LtiJson, StateSpaceRoundTripsExactly) {
  lti::StateSpace s = testing::mimo3();
  s.A(0, 0) = 0.1 + 0.2;  // not a short decimal
  s.Ts = 0.05;
  s.states = {"u", "w", "q"};
  const lti::StateSpace back = lti_from_json(json::parse(to_json(s).dump()), "test");
  EXPECT_EQ(back.A, s.A);
  EXPECT_EQ(back.B, s.B);
  EXPECT_EQ(back.C, s.C);
  EXPECT_EQ(back.D, s.D);
  EXPECT_EQ(back.Ts, s.Ts);
  EXPECT_EQ(back.states, s.states);
  EXPECT_EQ(back.inputs, s.inputs);
  // A static gain (no states) too.
  const lti::StateSpace g =
      lti::StateSpace::gain((Eigen::MatrixXd(2, 3) << 1, 2, 3, 4, 5, 6).finished());
  const lti::StateSpace gb = lti_from_json(json::parse(to_json(g).dump()), "gain");
  EXPECT_EQ(gb.num_states(), 0);
  EXPECT_EQ(gb.D, g.D);
}

TEST(LtiJson, AcceptsTransferFunctionNumberAndDiagonalForms) {
  const lti::StateSpace tf1 = lti_from_json(json::parse(R"({"num":[2],"den":[5,1]})"), "W");
  EXPECT_NEAR(dc_gain(tf1)(0, 0), 2.0, 1e-15);
  EXPECT_NEAR(poles(tf1)(0).real(), -0.2, 1e-15);
  const lti::StateSpace k = lti_from_json(json(3.5), "K");
  EXPECT_EQ(k.num_states(), 0);
  EXPECT_EQ(k.D(0, 0), 3.5);
  // A number repeated on 3 channels. (Fuzzing finding, docs/reliability.md: building this
  // diagonal copied rows of the gains' empty C matrices, undefined behaviour that UBSan reports,
  // so this line fails in a sanitized build without the fix.)
  const lti::StateSpace k3 = lti_from_json(json(2.0), "K", 3);
  EXPECT_EQ(k3.D, 2.0 * Eigen::MatrixXd::Identity(3, 3));
  EXPECT_EQ(k3.num_states(), 0);
  // A gain among the entries of a list: the same path.
  const lti::StateSpace k2 = lti_from_json(json::parse("[2.5, 4]"), "K");
  EXPECT_EQ(k2.D, Eigen::Vector2d(2.5, 4.0).asDiagonal().toDenseMatrix());
  // A list: a diagonal weight.
  const lti::StateSpace w = lti_from_json(json::parse(R"([{"num":[1],"den":[1,1]}, 4])"), "W");
  ASSERT_EQ(w.num_inputs(), 2);
  const Eigen::MatrixXd g0 = dc_gain(w);
  EXPECT_NEAR(g0(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(g0(1, 1), 4.0, 1e-15);
  EXPECT_EQ(g0(0, 1), 0.0);
  EXPECT_EQ(g0(1, 0), 0.0);
  // One TF for a two-channel signal: on both diagonal entries.
  const lti::StateSpace w2 = lti_from_json(json::parse(R"({"num":[1],"den":[1,1]})"), "W", 2);
  EXPECT_EQ(w2.num_states(), 2);
  EXPECT_NEAR(dc_gain(w2)(1, 1), 1.0, 1e-15);
  // The transfer-matrix form that `keelson tf` writes.
  const json tm = to_json(tf(testing::mimo3()));
  const lti::StateSpace back = lti_from_json(tm, "tf.json");
  testing::expect_matrix_near(freqresp(back, 0.7), freqresp(testing::mimo3(), 0.7), 1e-10,
                              "transfer matrix");
  // Discrete TF.
  EXPECT_EQ(lti_from_json(json::parse(R"({"num":[1],"den":[1,-0.5],"Ts":0.1})"), "D").Ts, 0.1);
}

TEST(LtiJson, ErrorsNameTheField) {
  auto parse = [](const char* text) { return lti_from_json(json::parse(text), "P.json"); };
  expect_error_containing<InputError>(
      [&] { parse(R"({"A":[[1,0],[0,1]],"B":[[1,0],[1,0,2]],"C":[[1,0]],"D":[[0,0]]})"); },
      {"P.json: B row 2 has 3 entries, expected 2"});
  expect_error_containing<InputError>([&] { parse(R"({"A":[[1]],"C":[[1]]})"); },
                                      {"P.json", "no \"B\""});
  expect_error_containing<InputError>(
      [&] { parse(R"({"A":[[1]],"B":[[1]],"C":[["x"]],"D":[[0]]})"); },
      {"P.json: C row 1 entry 1 is not a number"});
  expect_error_containing<InputError>(
      [&] { parse(R"({"A":[[1,2]],"B":[[1]],"C":[[1]],"D":[[0]]})"); },
      {"P.json: A must be square"});
  expect_error_containing<InputError>(
      [&] { parse(R"({"A":[[1]],"B":[[1],[2]],"C":[[1]],"D":[[0]]})"); },
      {"P.json: B has 2 rows, expected 1", "one row per state"});
  expect_error_containing<InputError>(
      [&] { parse(R"({"A":[[1]],"B":[[1]],"C":[[1]],"D":[[0]],"inputs":["a","b"]})"); },
      {"P.json", "2 inputs names for 1 inputs"});
  expect_error_containing<InputError>(
      [&] { parse(R"({"A":[[1]],"B":[[1]],"C":[[1]],"D":[[0]],"Ts":-1})"); },
      {"P.json: Ts must be 0"});
  expect_error_containing<InputError>([&] { parse(R"({"num":[1,0,0],"den":[1,1]})"); },
                                      {"P.json", "improper"});
  expect_error_containing<InputError>([&] { parse(R"({"num":[1],"den":[]})"); },
                                      {"P.json: den must be a non-empty list"});
  expect_error_containing<InputError>([&] { parse(R"("gain")"); },
                                      {"P.json: expected a state-space object"});
  expect_error_containing<InputError>([&] { parse(R"([{"num":[1],"den":[1,1]}, "x"])"); },
                                      {"P.json: entry 2 must be a number or a transfer function"});
  expect_error_containing<InputError>([&] { lti_from_json(json::parse("[1, 2]"), "W", 3); },
                                      {"W: the diagonal weight has 2 entries, expected 3"});
  expect_error_containing<InputError>([&] { lti_from_json(to_json(testing::mimo3()), "W", 3); },
                                      {"W: the model is 2x2", "expected 3x3"});
  // An omitted D is built as zeros only up to 2^24 entries: B 1 x 4097 and C 4097 x 1.
  json wide = {{"A", {{1.0}}}, {"B", {std::vector<double>(4097, 1.0)}}, {"C", json::array()}};
  for (int k = 0; k < 4097; ++k) wide["C"].push_back({1.0});
  expect_error_containing<InputError>(
      [&] { lti_from_json(wide, "P.json"); },
      {"P.json: D: 4097 x 4097 implied zero entries, more than the 16777216"});
}

TEST(LtiJson, FileErrorsNameTheFile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "keelson_lti_json";
  std::filesystem::create_directories(dir);
  const std::string bad = (dir / "bad.json").string();
  std::ofstream(bad) << "{\"A\": [[1, }";
  expect_error_containing<InputError>([&] { load_lti_file(bad); }, {bad, "not valid JSON"});
  expect_error_containing<InputError>([&] { load_lti_file((dir / "missing.json").string()); },
                                      {"missing.json", "cannot read", "No such file or directory"});
  const std::string good = (dir / "good.json").string();
  std::ofstream(good) << to_json(testing::mimo4()).dump();
  EXPECT_EQ(load_lti_file(good).A, testing::mimo4().A);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace keelson::lti
