// LTI toolbox timings: Lyapunov solve, H-infinity norm, balanced truncation, ZOH discretisation
// and transmission zeros on random stable models of n states (2 inputs, 2 outputs).
// Run: ./build/benchmarks/lti_bench
#include <random>

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "keelson/lti/frequency_response.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/matrix_equations.hpp"
#include "keelson/lti/norms.hpp"

namespace {

keelson::lti::StateSpace random_stable(int n) {
  std::mt19937 rng(42);
  std::normal_distribution<double> normal;
  auto random = [&](int r, int c) {
    return Eigen::MatrixXd(Eigen::MatrixXd::NullaryExpr(r, c, [&] { return normal(rng); }));
  };
  keelson::lti::StateSpace s;
  s.A = random(n, n);
  const double abscissa =
      Eigen::EigenSolver<Eigen::MatrixXd>(s.A, false).eigenvalues().real().maxCoeff();
  s.A -= (abscissa + 0.1) * Eigen::MatrixXd::Identity(n, n);
  s.B = random(n, 2);
  s.C = random(2, n);
  s.D = Eigen::MatrixXd::Zero(2, 2);
  keelson::lti::assign_default_names(s);
  return s;
}

void BM_Lyap(benchmark::State& state) {
  const keelson::lti::StateSpace s = random_stable(static_cast<int>(state.range(0)));
  const Eigen::MatrixXd Q = s.B * s.B.transpose();
  for (auto _ : state) benchmark::DoNotOptimize(keelson::lti::lyap(s.A, Q));
}
BENCHMARK(BM_Lyap)->Arg(10)->Arg(30)->Arg(100)->Unit(benchmark::kMicrosecond);

void BM_HinfNorm(benchmark::State& state) {
  const keelson::lti::StateSpace s = random_stable(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(keelson::lti::hinf_norm(s));
}
BENCHMARK(BM_HinfNorm)->Arg(10)->Arg(30)->Unit(benchmark::kMicrosecond);

void BM_Balred(benchmark::State& state) {
  const keelson::lti::StateSpace s = random_stable(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(keelson::lti::balred(s, 4));
}
BENCHMARK(BM_Balred)->Arg(10)->Arg(30)->Unit(benchmark::kMicrosecond);

void BM_C2dZoh(benchmark::State& state) {
  const keelson::lti::StateSpace s = random_stable(static_cast<int>(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(keelson::lti::c2d(s, 0.1, keelson::lti::Discretization::Zoh));
}
BENCHMARK(BM_C2dZoh)->Arg(10)->Arg(30)->Unit(benchmark::kMicrosecond);

void BM_TransmissionZeros(benchmark::State& state) {
  const keelson::lti::StateSpace s = random_stable(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(keelson::lti::transmission_zeros(s));
}
BENCHMARK(BM_TransmissionZeros)->Arg(10)->Arg(30)->Unit(benchmark::kMicrosecond);

// 200 points of G(jw), 1e-2..1e2 rad/s: one FrequencyResponse (balanced and reduced to Hessenberg
// form once, O(n^2) per point) against a fresh lti::freqresp per point (checks, balances and
// reduces again every time, as every sweep here did before).
std::vector<double> sweep_frequencies() {
  std::vector<double> w;
  for (int k = 0; k < 200; ++k) w.push_back(std::pow(10.0, -2.0 + 4.0 * k / 199.0));
  return w;
}

void BM_FrequencySweepOneEvaluator(benchmark::State& state) {
  const keelson::lti::StateSpace s = random_stable(static_cast<int>(state.range(0)));
  const std::vector<double> w = sweep_frequencies();
  for (auto _ : state) {
    const keelson::lti::FrequencyResponse G(s);
    for (double x : w) benchmark::DoNotOptimize(G(x));
  }
}
BENCHMARK(BM_FrequencySweepOneEvaluator)->Arg(10)->Arg(40)->Arg(100)->Unit(benchmark::kMicrosecond);

void BM_FrequencySweepPerPointFreqresp(benchmark::State& state) {
  const keelson::lti::StateSpace s = random_stable(static_cast<int>(state.range(0)));
  const std::vector<double> w = sweep_frequencies();
  for (auto _ : state)
    for (double x : w) benchmark::DoNotOptimize(keelson::lti::freqresp(s, x));
}
BENCHMARK(BM_FrequencySweepPerPointFreqresp)
    ->Arg(10)
    ->Arg(40)
    ->Arg(100)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
