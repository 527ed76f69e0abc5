// Cascaded PID loops (pid.hpp, "cascades"): the outer plant seen through the closed inner loop,
// the cascade as one LTI controller, and inner-then-outer tuning (Fossen 2011, sec. 12.2;
// Astrom & Hagglund 2006, sec. 9.2: tune the inner loop first, then the outer on it).
#include "keelson/common/error.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/synthesis/pid.hpp"

namespace keelson::synthesis {

namespace {

lti::StateSpace output_row(const lti::StateSpace& G, int row) {
  lti::StateSpace s = G;
  s.C = G.C.row(row);
  s.D = G.D.row(row);
  s.outputs = {G.outputs[static_cast<size_t>(row)]};
  return s;
}

void check_two_output_plant(const lti::StateSpace& G2) {
  G2.validate("PID cascade: plant");
  if (G2.num_inputs() != 1 || G2.num_outputs() != 2 || G2.is_discrete())
    throw InputError(
        "PID cascade: the plant must be continuous with one input and the outputs {y_inner, "
        "y_outer}, is " +
        std::to_string(G2.num_outputs()) + "x" + std::to_string(G2.num_inputs()));
}

}  // namespace

// Lower LFT of P = [r_inner, u] -> [y_outer; r_inner; y_inner] with the inner PID (r, y) -> u.
lti::StateSpace cascade_outer_plant(const lti::StateSpace& G2, const Pid& inner) {
  check_two_output_plant(G2);
  const int n = G2.num_states();
  lti::StateSpace P;
  P.A = G2.A;
  P.B = Eigen::MatrixXd::Zero(n, 2);
  P.B.col(1) = G2.B.col(0);
  P.C = Eigen::MatrixXd::Zero(3, n);
  P.C.row(0) = G2.C.row(1);
  P.C.row(2) = G2.C.row(0);
  P.D = Eigen::MatrixXd::Zero(3, 2);
  P.D(0, 1) = G2.D(1, 0);
  P.D(1, 0) = 1.0;
  P.D(2, 1) = G2.D(0, 0);
  P.states = G2.states;
  assign_default_names(P);
  lti::StateSpace outer = lti::lft(P, pid_state_space(inner), 2, 1);
  outer.inputs = {"r_inner"};
  outer.outputs = {G2.outputs[1]};
  return outer;
}

// v = K_o(r, y_outer), u = K_i(v, y_inner), written out block by block.
lti::StateSpace pid_cascade_state_space(const PidCascade& c) {
  const lti::StateSpace o = pid_state_space(c.outer), i = pid_state_space(c.inner);
  const int no = o.num_states(), ni = i.num_states();
  lti::StateSpace k;
  k.A = Eigen::MatrixXd::Zero(no + ni, no + ni);
  k.B = Eigen::MatrixXd::Zero(no + ni, 3);
  k.C = Eigen::MatrixXd::Zero(1, no + ni);
  k.D = Eigen::MatrixXd::Zero(1, 3);
  const Eigen::VectorXd bir = i.B.col(0);  // inner state <- its reference v
  k.A.topLeftCorner(no, no) = o.A;
  k.A.bottomRightCorner(ni, ni) = i.A;
  k.A.bottomLeftCorner(ni, no) = bir * o.C;
  k.B.topRows(no).leftCols(2) = o.B;
  k.B.bottomRows(ni).leftCols(2) = bir * o.D;
  k.B.bottomRows(ni).col(2) = i.B.col(1);
  const double dir = i.D(0, 0);
  k.C.leftCols(no) = dir * o.C;
  k.C.rightCols(ni) = i.C;
  k.D.leftCols(2) = dir * o.D;
  k.D(0, 2) = i.D(0, 1);
  for (const auto& s : o.states) k.states.push_back("outer_" + s);
  for (const auto& s : i.states) k.states.push_back("inner_" + s);
  k.inputs = {"r", "y_outer", "y_inner"};
  k.outputs = {"u"};
  return k;
}

namespace {

// The hold delay in series at the plant input (2nd-order Pade, as `keelson tune-pid`).
lti::StateSpace with_hold(const lti::StateSpace& G2, double delay) {
  check_two_output_plant(G2);
  return delay > 0.0 ? lti::series(pade(delay, 2), G2) : G2;
}

}  // namespace

// The outer state (psi, z) is unobservable from y_inner: its pole at 0 would stay a pole of the
// inner closed loop, so the inner loop is tuned on the minimal realisation.
lti::StateSpace cascade_inner_plant(const lti::StateSpace& G2, double delay) {
  return lti::minreal(output_row(with_hold(G2, delay), 0));
}

lti::StateSpace cascade_held_outer_plant(const lti::StateSpace& G2, const Pid& inner, double delay,
                                         double input_delay, int pade_order) {
  const lti::StateSpace G = input_delay > 0.0 ? lti::series(pade(input_delay, pade_order), G2) : G2;
  return lti::minreal(cascade_outer_plant(with_hold(G, delay), inner));
}

namespace {

void check_cascade_delays(const PidTuningOptions& outer) {
  if (outer.delay != 0.0)
    throw InputError(
        "PID cascade: give the plant's input delay as the inner loop's delay (it is inside "
        "the outer loop's plant), not the outer's");
}

lti::StateSpace outer_plant_of(const lti::StateSpace& G2, const Pid& inner_pid,
                               const PidTuningOptions& inner, double delay) {
  return cascade_held_outer_plant(G2, inner_pid, delay, inner.delay, inner.delay_pade_order);
}

}  // namespace

PidCascadeTuning tune_pid_cascade(const lti::StateSpace& G2, const PidTuningOptions& inner,
                                  const PidTuningOptions& outer, double delay) {
  check_cascade_delays(outer);
  PidCascadeTuning t;
  t.inner = tune_pid(cascade_inner_plant(G2, delay),
                     process_model_from_state_space(output_row(G2, 0), delay), inner);
  t.outer_plant = outer_plant_of(G2, t.inner.pid, inner, delay);
  t.outer = tune_pid(t.outer_plant, process_model_from_state_space(t.outer_plant), outer);
  return t;
}

MultiModelCascadeTuning tune_pid_cascade_multi_model(const std::vector<CascadePlant>& plants,
                                                     const PidTuningOptions& inner,
                                                     const PidTuningOptions& outer,
                                                     MultiModelCost cost, double delay) {
  check_cascade_delays(outer);
  std::vector<PidPlant> inner_models, outer_models;
  for (const CascadePlant& p : plants)
    inner_models.push_back({p.name, cascade_inner_plant(p.G2, delay),
                            process_model_from_state_space(output_row(p.G2, 0), delay),
                            inner.delay});
  PidTuningOptions inner_common = inner;
  inner_common.delay = 0.0;  // each model's, above
  MultiModelCascadeTuning t;
  t.inner = tune_pid_multi_model(inner_models, inner_common, cost);
  for (const CascadePlant& p : plants) {
    t.outer_plants.push_back(outer_plant_of(p.G2, t.inner.pid, inner, delay));
    outer_models.push_back(
        {p.name, t.outer_plants.back(), process_model_from_state_space(t.outer_plants.back())});
  }
  t.outer = tune_pid_multi_model(outer_models, outer, cost);
  return t;
}

}  // namespace keelson::synthesis
