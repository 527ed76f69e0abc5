// keelson/export/internal/steps.hpp: the steps of export_controller (export.hpp), for the export
// module and its tests only: the controller the code is generated from, the generated header and
// self-test of a prepared controller, and the reference controllers the self-tests are recorded
// from. Not part of the installed package (docs/cmake.md, "Public headers"); its declarations may
// change with the generated code.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "keelson/export/controller.hpp"
#include "keelson/export/export.hpp"
#include "keelson/export/operating_point.hpp"
#include "keelson/synthesis/mpc.hpp"
#include "keelson/synthesis/pid_cascade_controller.hpp"
#include "keelson/synthesis/pid_controller.hpp"
#include "keelson/synthesis/qp.hpp"

namespace keelson::exporting {

// The controller the code is generated from, and the generated header and self-test of a
// prepared controller.
DiscreteController read_state_space_controller(const nlohmann::json& j, const std::string& context,
                                               const ExportOptions& options);
std::string state_space_header(const DiscreteController& c, const ExportOptions& options,
                               const std::optional<OperatingPoint>& op = std::nullopt);
std::string state_space_selftest(const DiscreteController& c, const ExportOptions& options,
                                 const std::optional<OperatingPoint>& op = std::nullopt);

// PID loops ("type":"pid", synthesis/pid_controller.hpp): the reference is PidController with the
// exported code's rule for a non-finite reference or measurement (hold the last output, state
// unchanged, kStatusNonFiniteInput) and the status bits of the generated code.
class PidReference {
 public:
  explicit PidReference(synthesis::PidControllerConfig config);
  Eigen::VectorXd step(const Eigen::VectorXd& r, const Eigen::VectorXd& y);
  void reset();
  void transfer(const Eigen::VectorXd& r, const Eigen::VectorXd& y, const Eigen::VectorXd& u);
  unsigned status() const { return status_; }
  const synthesis::PidController& pid() const { return pid_; }

 private:
  synthesis::PidController pid_;
  Eigen::VectorXd u_;
  unsigned status_ = 0;
};
std::string pid_header(const synthesis::PidControllerConfig& config, const ExportOptions& options,
                       const std::optional<OperatingPoint>& op = std::nullopt);
std::string pid_selftest(const synthesis::PidControllerConfig& config, const ExportOptions& options,
                         const std::optional<OperatingPoint>& op = std::nullopt);

// PID cascade ("type":"pid_cascade", synthesis/pid_cascade_controller.hpp): the reference is
// PidCascadeController with the same rule for a non-finite reference or measurement, and the
// status bits of the generated code: kStatusSaturated when the actuator command was clipped,
// kStatusSetpointLimited when the inner setpoint was clipped to the outer loop's limits.
class PidCascadeReference {
 public:
  explicit PidCascadeReference(synthesis::PidCascadeConfig config);
  double step(double r, double y_outer, double y_inner);
  void reset();
  void transfer(double r, double y_outer, double y_inner, double u);
  unsigned status() const { return status_; }
  double inner_reference() const { return inner_reference_; }  // of the last (or held) sample
  const synthesis::PidCascadeController& cascade() const { return cascade_; }

 private:
  synthesis::PidCascadeController cascade_;
  double u_ = 0.0, inner_reference_ = 0.0;
  unsigned status_ = 0;
};
std::string pid_cascade_header(const synthesis::PidCascadeConfig& config,
                               const ExportOptions& options,
                               const std::optional<OperatingPoint>& op = std::nullopt);
std::string pid_cascade_selftest(const synthesis::PidCascadeConfig& config,
                                 const ExportOptions& options,
                                 const std::optional<OperatingPoint>& op = std::nullopt);

// MPC ("type":"mpc"): the controller rebuilt from the file's fields (InputError naming an unknown
// or bad field, or a "qp" that differs from the rebuilt one), and its warm-start map (row ->
// the row expected active one sample later, -1 none), the rule of MpcController.
synthesis::MpcController read_mpc_controller(const nlohmann::json& j, const std::string& context);
std::vector<int> mpc_warm_start_map(const synthesis::MpcController& mpc);

// The MPC loop a file describes: the controller and, from the fields `keelson design` adds, the
// preview length ("preview": 0, the reference held over the horizon, or the horizon N, the
// caller passes r_{k+1}..r_{k+N}) and the offset-free observer ("observer": null or
// MpcObserver::to_json(), checked against the controller's plant and disturbance model).
struct MpcLoop {
  MpcLoop(synthesis::MpcController m) : mpc(std::move(m)) {}  // NOLINT: no observer, no preview
  synthesis::MpcController mpc;
  int preview = 0;
  std::optional<synthesis::MpcObserver> observer;
};
MpcLoop read_mpc_loop(const nlohmann::json& j, const std::string& context);

// The reference of the generated MPC: MpcController::step with the exported code's rule for a
// non-finite input (hold the last output, warm start unchanged, kStatusNonFiniteInput), its QP
// status as kStatusMaxIterations / kStatusInfeasible, and the QP's active set (read from the
// same QP solved beside the library's, which must agree with it exactly: NumericalError else).
// With an observer, step(y, r) is the loop of verification::ModelPredictive: the observer
// initialised from the first measurement, its measurement update, the MPC on the estimates with
// the last output as u_prev, the time update with the output applied. A sample with a non-finite
// measurement or reference has no measurement update and holds the output (the time update
// still runs, with the held output: a missed measurement, Kalman's rule).
class MpcReference {
 public:
  explicit MpcReference(MpcLoop loop);
  Eigen::VectorXd step(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                       const Eigen::VectorXd& r, const Eigen::VectorXd& d);
  Eigen::VectorXd step(const Eigen::VectorXd& y, const Eigen::VectorXd& r);  // with the observer
  void reset();
  unsigned status() const { return status_; }
  int iterations() const { return iterations_; }
  const std::vector<bool>& active() const { return active_; }  // per QP row
  const Eigen::VectorXd& solution() const { return z_; }       // the QP's z = [U; eps]
  const synthesis::MpcController& mpc() const { return loop_.mpc; }

 private:
  MpcLoop loop_;
  std::optional<synthesis::MpcObserver> observer_;  // the running filter (loop_'s is the design)
  synthesis::DualActiveSetQp<double> shadow_;
  std::vector<int> shift_, hint_;
  std::vector<bool> active_;
  Eigen::VectorXd u_, z_;
  unsigned status_ = 0;
  int iterations_ = 0;
  bool started_ = false;  // the observer is initialised from the first finite measurement
};
// Condition number of the QP Hessian, and the float self-test tolerance (relative to the smallest
// input peak `peak` of the recording) derived from it and the soft-constraint penalty
// (codegen_mpc.cpp and docs/export.md, "MPC").
double mpc_qp_condition(const synthesis::MpcController& mpc);
double mpc_float_tolerance(const synthesis::MpcController& mpc, double peak);
std::string mpc_header(const MpcLoop& loop, const ExportOptions& options,
                       const std::optional<OperatingPoint>& op = std::nullopt);
std::string mpc_selftest(const MpcLoop& loop, const ExportOptions& options,
                         const std::optional<OperatingPoint>& op = std::nullopt);

}  // namespace keelson::exporting
