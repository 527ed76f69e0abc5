// Export of PID loops (synthesis/pid_controller.hpp): the generated code, built with g++ and
// clang++, replays sequences recorded from synthesis::PidController (with a bumpless transfer, a
// reset and non-finite samples in them) to 1e-12 in double and 1e-5 in float.

#include <string>

#include <gtest/gtest.h>

#include "export/compile_helpers.hpp"
#include "keelson/common/error.hpp"
#include "keelson/export/export.hpp"

namespace keelson::exporting {
namespace {

using nlohmann::json;

// Two loops through a 3 x 2 decoupler, Tustin, back-calculation on both.
json decoupled_file() {
  return json::parse(R"({"type":"pid","Ts":0.05,"discretisation":"tustin",
    "loops":[{"name":"depth","measurement":"z","reference":"z_ref","output":"v_depth",
              "Kp":0.8,"Ki":0.2,"Kd":0.5,"Tf":0.1,"b":1,"c":0,
              "anti_windup":"back_calculation","Tt":1.0},
             {"name":"pitch","measurement":"theta","reference":"theta_ref","output":"v_pitch",
              "Kp":1.5,"Ki":0.4,"Kd":0.1,"Tf":0.05,"b":0.7,"c":0.2,
              "anti_windup":"back_calculation","Tt":0.5}],
    "decoupler":[[1,0.3],[0.2,1],[0.5,-0.5]],
    "actuators":["delta_s","delta_b","delta_t"],
    "actuator_limits":[[-0.4,0.4],[-0.3,0.3],[null,0.5]]})");
}

// Two independent loops, backward Euler: clamping, and a PD loop (Ki = 0) with one-sided limit.
json independent_file() {
  return json::parse(R"({"type":"pid","Ts":0.1,"discretisation":"backward_euler",
    "loops":[{"name":"depth","measurement":"z","reference":"z_ref","output":"delta_s",
              "Kp":0.8,"Ki":0.2,"Kd":0.5,"Tf":0.1,"b":1,"c":0,"u_min":-0.3,"u_max":0.3,
              "anti_windup":"clamping"},
             {"name":"heading","measurement":"psi","reference":"psi_ref","output":"delta_r",
              "Kp":1.5,"Ki":0.0,"Kd":0.3,"Tf":0.2,"b":0.5,"c":1,"u_min":null,"u_max":0.4,
              "anti_windup":"none"}],
    "decoupler":null, "actuators":["delta_s","delta_r"]})");
}

ExportOptions named(const std::string& ns) {
  ExportOptions o;
  o.name_space = ns;
  return o;
}

TEST(PidExport, ReferenceHoldsOnNonFiniteInputAndFlagsSaturation) {
  PidReference ref(synthesis::pid_controller_config_from_json(independent_file(), "pid"));
  const Eigen::Vector2d r(5.0, 0.0), y(0.0, 0.0);
  const Eigen::VectorXd u = ref.step(r, y);
  EXPECT_DOUBLE_EQ(u[0], 0.3);  // Kp * 5 = 4 > 0.3: clipped
  EXPECT_EQ(ref.status(), kStatusSaturated);
  const Eigen::VectorXd held = ref.step(r, Eigen::Vector2d(std::nan(""), 0.0));
  EXPECT_EQ(held, u);
  EXPECT_EQ(ref.status(), kStatusNonFiniteInput);
}

TEST(PidExport, ReportAndRefusals) {
  const ExportResult r = export_controller(decoupled_file(), "pid.json", named("pid_dec"));
  EXPECT_EQ(r.report["kind"], "pid");
  EXPECT_EQ(r.report["decoupler"], true);
  EXPECT_EQ(r.report["discretisation"]["method"], "tustin");
  EXPECT_NE(r.files[0].content.find("class Controller"), std::string::npos);
  json bad = decoupled_file();
  bad["loops"][1].erase("Tt");
  try {
    export_controller(bad, "pid.json", named("pid_dec"));
    ADD_FAILURE() << "a back-calculation loop without Tt was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Tt"), std::string::npos) << e.what();
  }
}

TEST(GeneratedPid, DecoupledTustinBackCalculationReproducesTheLibrary) {
  testing::expect_exported_selftest_passes("pid_dec", decoupled_file(), named("pid_dec"));
}

TEST(GeneratedPid, IndependentBackwardEulerClampingReproducesTheLibrary) {
  testing::expect_exported_selftest_passes("pid_ind", independent_file(), named("pid_ind"));
}

}  // namespace
}  // namespace keelson::exporting
