// Time per sample of exported controllers (issue 9) against the library reference, generated code
// in double and float (headers committed in tests/export/generated/, checked to be current by
// tests/export/committed_headers_test.cpp):
//  - the REMUS 100 depth controller of tests/export/ (discrete LQR with integral action, 4
//    measurements, 1 state, observer anti-windup) vs keelson::exporting's Eigen
//    StateSpaceController;
//  - the REMUS 100 depth MPC `keelson design` writes (4 states, fin bounds, horizon 40: QP of 40
//    variables and 80 rows) vs synthesis::MpcController::step;
//  - the REMUS 100 depth MPC `keelson design` writes by default, with its offset-free observer
//    and the reference preview (tests/export/mpc_observer_depth_controller.json: 4 measurements,
//    4 state disturbances, horizon 40, Ts 0.05 s) vs the library loop MpcObserver +
//    MpcController;
//  - two PID loops through a 3 x 2 decoupler (tests/export/pid_decoupled_controller.json) vs
//    synthesis::PidController::step;
//  - two PID loops through an inverted dynamic decoupler, one state per cross-path, Tustin, with
//    back-calculation (tests/export/pid_inverted_controller.json) vs
//    synthesis::PidController::step. The signals below keep an actuator clipped in every sample
//    (counter `saturated`: the fraction of samples), so each step solves the saturated algebraic
//    loop by Gauss-Seidel sweeps, the only per-sample work that varies: the worst case;
//  - the REMUS 100 depth PID cascade `keelson design` writes by default (z -> theta -> delta_s,
//    tests/export/pid_cascade_depth_controller.json) vs synthesis::PidCascadeController::step.
// Inputs vary every call (slow sines, with saturation) so nothing folds.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <benchmark/benchmark.h>

#include "../tests/export/generated/mpc_depth.hpp"
#include "../tests/export/generated/mpc_observer_depth.hpp"
#include "../tests/export/generated/pid_cascade_depth.hpp"
#include "../tests/export/generated/pid_decoupled.hpp"
#include "../tests/export/generated/pid_inverted.hpp"
#include "../tests/export/generated/remus_depth.hpp"
#include "keelson/export/export.hpp"
#include "keelson/export/internal/steps.hpp"

namespace {

template <typename Scalar>
void BM_GeneratedDepthController(benchmark::State& state) {
  remus_depth::Controller<Scalar> k;
  typename remus_depth::Controller<Scalar>::Input e{};
  int n = 0;
  for (auto _ : state) {
    const Scalar s = static_cast<Scalar>(std::sin(0.01 * ++n));
    e[1] = Scalar(0.01) * s;
    e[3] = Scalar(5) * s;
    benchmark::DoNotOptimize(k.step(e));
  }
}
BENCHMARK(BM_GeneratedDepthController<double>);
BENCHMARK(BM_GeneratedDepthController<float>);

void BM_LibraryDepthController(benchmark::State& state) {
  keelson::exporting::ExportOptions o;
  o.name_space = "remus_depth";
  keelson::exporting::StateSpaceController k(keelson::exporting::read_state_space_controller(
      nlohmann::json::parse(R"({"A":[[1]],"B":[[0,0,0,0.1]],"C":[[-0.0088]],
        "D":[[2.06,1.13,0.57,-0.126]],"Ts":0.1,"u_min":[-0.237],"u_max":[0.237]})"),
      "bench", o));
  Eigen::VectorXd e = Eigen::VectorXd::Zero(4);
  int n = 0;
  for (auto _ : state) {
    const double s = std::sin(0.01 * ++n);
    e[1] = 0.01 * s;
    e[3] = 5 * s;
    benchmark::DoNotOptimize(k.step(e));
  }
}
BENCHMARK(BM_LibraryDepthController);

nlohmann::json controller_file(const char* name) {
  std::ifstream in(std::filesystem::path(__FILE__).parent_path() / "../tests/export" / name);
  return nlohmann::json::parse(in);
}

// The MPC's state: a depth error swinging +-3 m (the fin saturates for part of each swing, so
// the active set changes) and a pitch following it, the last move fed back as u_prev.
template <typename Vector>
void depth_mpc_state(Vector& x, int n) {
  using T = typename Vector::value_type;  // double, or float for the generated <float> code
  const double s = std::sin(0.005 * n);
  x[2] = static_cast<T>(0.05 * s);
  x[3] = static_cast<T>(3.0 * s);
}

template <typename Scalar>
void BM_GeneratedDepthMpc(benchmark::State& state) {
  mpc_depth::Controller<Scalar> k;
  typename mpc_depth::Controller<Scalar>::State x{};
  typename mpc_depth::Controller<Scalar>::Input u{};
  const typename mpc_depth::Controller<Scalar>::Reference r{};
  int n = 0, iterations = 0;
  for (auto _ : state) {
    depth_mpc_state(x, ++n);
    u = k.step(x, u, r);
    iterations += k.iterations();
    benchmark::DoNotOptimize(u);
  }
  state.counters["qp_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_GeneratedDepthMpc<double>);
BENCHMARK(BM_GeneratedDepthMpc<float>);

void BM_LibraryDepthMpc(benchmark::State& state) {
  keelson::synthesis::MpcController mpc = keelson::exporting::read_mpc_controller(
      controller_file("mpc_depth_controller.json"), "bench");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4), u = Eigen::VectorXd::Zero(1);
  const Eigen::VectorXd r = Eigen::VectorXd::Zero(1);
  int n = 0, iterations = 0;
  for (auto _ : state) {
    depth_mpc_state(x, ++n);
    const keelson::synthesis::MpcStep s = mpc.step(x, u, r);
    u = s.u;
    iterations += s.iterations;
    benchmark::DoNotOptimize(u.data());
  }
  state.counters["qp_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_LibraryDepthMpc);

// The depth MPC `keelson design` writes by default (horizon 40, a state disturbance per state,
// the observer measuring every state, the reference previewed): measurements swinging as above,
// the preview r_j a +-2 m sine sampled j samples ahead.
template <typename Measurement, typename Preview>
void observer_mpc_signals(Measurement& y, Preview& preview, int n) {
  depth_mpc_state(y, n);
  for (int j = 0; j < static_cast<int>(preview.size()); ++j)
    preview[j] = static_cast<typename Preview::value_type>(2.0 * std::sin(0.005 * (n + j + 1)));
}

template <typename Scalar>
void BM_GeneratedObserverMpc(benchmark::State& state) {
  using K = mpc_observer_depth::Controller<Scalar>;
  K k;
  typename K::Measurement y{};
  typename K::Preview r{};
  int n = 0, iterations = 0;
  for (auto _ : state) {
    observer_mpc_signals(y, r, ++n);
    benchmark::DoNotOptimize(k.step(y, r));
    iterations += k.iterations();
  }
  state.counters["qp_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_GeneratedObserverMpc<double>);
BENCHMARK(BM_GeneratedObserverMpc<float>);

// The same loop in the library: MpcObserver update, MpcController::step, MpcObserver predict
// (verification::ModelPredictive's sample).
void BM_LibraryObserverMpc(benchmark::State& state) {
  keelson::exporting::MpcLoop loop = keelson::exporting::read_mpc_loop(
      controller_file("mpc_observer_depth_controller.json"), "bench");
  keelson::synthesis::MpcObserver& o = *loop.observer;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(4), u = Eigen::VectorXd::Zero(1);
  Eigen::VectorXd r = Eigen::VectorXd::Zero(loop.mpc.spec().horizon);
  int n = 0, iterations = 0;
  o.initialise(y);
  for (auto _ : state) {
    observer_mpc_signals(y, r, ++n);
    o.update(y);
    const keelson::synthesis::MpcStep s = loop.mpc.step(o.state(), u, r, o.disturbance());
    o.predict(s.u);
    u = s.u;
    iterations += s.iterations;
    benchmark::DoNotOptimize(u.data());
  }
  state.counters["qp_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_LibraryObserverMpc);

template <typename Vector>
void pid_signals(Vector& r, Vector& y, int n) {
  using T = typename Vector::value_type;
  const double s = std::sin(0.01 * n);
  r[0] = static_cast<T>(2.0 * (s > 0 ? 1 : -1));
  r[1] = static_cast<T>(0.1 * s);
  y[0] = static_cast<T>(1.5 * s);
  y[1] = static_cast<T>(0.05 * std::cos(0.01 * n));
}

// The fraction of samples with an actuator clipped, as a counter.
benchmark::Counter saturated_fraction(int saturated) {
  return benchmark::Counter(saturated, benchmark::Counter::kAvgIterations);
}

template <template <class> class Controller, typename Scalar>
void generated_pid(benchmark::State& state) {
  Controller<Scalar> k;
  typename Controller<Scalar>::Loops r{}, y{};
  int n = 0, saturated = 0;
  for (auto _ : state) {
    pid_signals(r, y, ++n);
    benchmark::DoNotOptimize(k.step(r, y));
    saturated += (k.status() & 1u) != 0u;  // kStatusSaturated
  }
  state.counters["saturated"] = saturated_fraction(saturated);
}

void library_pid(benchmark::State& state, const char* controller) {
  keelson::synthesis::PidController k(
      keelson::synthesis::pid_controller_config_from_json(controller_file(controller), "bench"));
  Eigen::VectorXd r = Eigen::VectorXd::Zero(2), y = Eigen::VectorXd::Zero(2);
  int n = 0, saturated = 0;
  for (auto _ : state) {
    pid_signals(r, y, ++n);
    benchmark::DoNotOptimize(k.step(r, y).data());
    saturated += k.saturated();
  }
  state.counters["saturated"] = saturated_fraction(saturated);
}

template <typename Scalar>
void BM_GeneratedDecoupledPid(benchmark::State& state) {
  generated_pid<pid_decoupled::Controller, Scalar>(state);
}
BENCHMARK(BM_GeneratedDecoupledPid<double>);
BENCHMARK(BM_GeneratedDecoupledPid<float>);

void BM_LibraryDecoupledPid(benchmark::State& state) {
  library_pid(state, "pid_decoupled_controller.json");
}
BENCHMARK(BM_LibraryDecoupledPid);

template <typename Scalar>
void BM_GeneratedInvertedPid(benchmark::State& state) {
  generated_pid<pid_inverted::Controller, Scalar>(state);
}
BENCHMARK(BM_GeneratedInvertedPid<double>);
BENCHMARK(BM_GeneratedInvertedPid<float>);

void BM_LibraryInvertedPid(benchmark::State& state) {
  library_pid(state, "pid_inverted_controller.json");
}
BENCHMARK(BM_LibraryInvertedPid);

// Depth and pitch of the cascade: a +-3 m depth error swinging slowly (the pitch setpoint and the
// fin saturate for part of each swing) and a pitch following it.
template <typename Scalar>
void cascade_signals(Scalar& r, Scalar& z, Scalar& theta, int n) {
  const double s = std::sin(0.005 * n);
  r = static_cast<Scalar>(3.0 * s);
  z = static_cast<Scalar>(0.5 * std::cos(0.005 * n));
  theta = static_cast<Scalar>(0.1 * s);
}

template <typename Scalar>
void BM_GeneratedPidCascade(benchmark::State& state) {
  pid_cascade_depth::Controller<Scalar> k;
  typename pid_cascade_depth::Controller<Scalar>::Measurements y{};
  Scalar r{};
  int n = 0;
  for (auto _ : state) {
    cascade_signals(r, y[0], y[1], ++n);
    benchmark::DoNotOptimize(k.step(r, y));
  }
}
BENCHMARK(BM_GeneratedPidCascade<double>);
BENCHMARK(BM_GeneratedPidCascade<float>);

void BM_LibraryPidCascade(benchmark::State& state) {
  keelson::synthesis::PidCascadeController k(keelson::synthesis::pid_cascade_config_from_json(
      controller_file("pid_cascade_depth_controller.json"), "bench"));
  double r = 0.0, z = 0.0, theta = 0.0;
  int n = 0;
  for (auto _ : state) {
    cascade_signals(r, z, theta, ++n);
    benchmark::DoNotOptimize(k.step(r, z, theta));
  }
}
BENCHMARK(BM_LibraryPidCascade);

}  // namespace

BENCHMARK_MAIN();
