// Timing of the synthesis kernels: CARE / DARE at n = 12, 50, 100, 200 (m = n/4 inputs,
// deterministic data that benchmarks/riccati_octave.m times in Octave) and H-infinity
// mixed-sensitivity synthesis (gamma bisection to the default relative tolerance 1e-3 +
// verification): the REMUS 100 diving subsystem at 1.5 m/s (delta_s -> z, four states) with
// second-order W_S and W_T and a constant W_U (augmented order 8), and a random stable SISO plant
// of order 20 (augmented order 21).
//
//   cmake --build build --target synthesis_bench &&
//     OPENBLAS_NUM_THREADS=1 ./build/benchmarks/synthesis_bench
#include <algorithm>
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>

#include "keelson/linearize/linearization.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/synthesis/hinf.hpp"
#include "keelson/synthesis/riccati.hpp"
#include "support/riccati_problems.hpp"

namespace {

using Eigen::MatrixXd;

using Data = keelson::testing::RiccatiProblem;
using keelson::testing::riccati_problem;

// Run with OPENBLAS_NUM_THREADS=1 (scripts/bench.sh sets it): single-core figures, as Octave's.
template <auto Solve>
void riccati_bench(benchmark::State& state, double a_scale) {
  const Data d = riccati_problem(static_cast<int>(state.range(0)), a_scale);
  keelson::synthesis::RiccatiSolution r;
  for (auto _ : state) benchmark::DoNotOptimize(r = Solve(d.A, d.B, d.Q, d.R, MatrixXd(), {}));
  state.counters["relative_residual"] = r.relative_residual;
  state.counters["refinement_steps"] = r.refinement_steps;
}

void BM_Care(benchmark::State& state) {
  riccati_bench<keelson::synthesis::care>(state, 1.0);
}
BENCHMARK(BM_Care)->Arg(12)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

void BM_Dare(benchmark::State& state) {
  riccati_bench<keelson::synthesis::dare>(state, 0.9);
}
BENCHMARK(BM_Dare)->Arg(12)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

// The ill-posed CARE of issue 25: n = 100 states driven by m = 3 inputs, whose controllability
// is lost to rounding beyond the first Krylov blocks. keelson refuses it (status counter: the
// RiccatiStatus, 4 = kSingularSubspace on 2026-12-24; Octave returns an X with residual 6.9e-3).
void BM_CareIllPosedRefusal(benchmark::State& state) {
  const Data d = riccati_problem(static_cast<int>(state.range(0)), 1.0, 3);
  keelson::synthesis::RiccatiSolution r;
  for (auto _ : state)
    benchmark::DoNotOptimize(r = keelson::synthesis::solve_care(d.A, d.B, d.Q, d.R));
  state.counters["status"] = static_cast<double>(r.status);
}
BENCHMARK(BM_CareIllPosedRefusal)->Arg(100)->Unit(benchmark::kMillisecond);

// A stable random SISO plant of order n (eigenvalues shifted into Re < -0.1).
keelson::lti::StateSpace random_plant(int n) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  keelson::lti::StateSpace g;
  g.A = MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); }) / std::sqrt(n);
  const double shift = g.A.eigenvalues().real().maxCoeff() + 0.1;
  g.A -= shift * MatrixXd::Identity(n, n);
  g.B = MatrixXd::NullaryExpr(n, 1, [&] { return normal(rng); });
  g.C = MatrixXd::NullaryExpr(1, n, [&] { return normal(rng); });
  g.D = MatrixXd::Zero(1, 1);
  return g;
}

void BM_MixsynRandom(benchmark::State& state) {
  const keelson::lti::StateSpace G = random_plant(static_cast<int>(state.range(0)));
  const keelson::lti::StateSpace Ws = keelson::synthesis::performance_weight(2.0, 0.1, 1e-3);
  const keelson::lti::StateSpace Wu = keelson::lti::StateSpace::gain(MatrixXd::Constant(1, 1, 0.1));
  for (auto _ : state) benchmark::DoNotOptimize(keelson::synthesis::mixsyn(G, &Ws, &Wu, nullptr));
  state.counters["augmented_order"] = static_cast<double>(G.num_states() + Ws.num_states());
}
BENCHMARK(BM_MixsynRandom)->Arg(20)->Unit(benchmark::kMillisecond);

// REMUS 100 diving, delta_s -> z, trimmed and linearised at 1.5 m/s, 10 m (outside the timing).
keelson::lti::StateSpace remus_depth_plant() {
  const keelson::modeling::Model model = keelson::modeling::load_model("remus100");
  keelson::linearize::OperatingPoint op;
  op.speed = 1.5;
  op.depth = 10.0;
  const keelson::lti::StateSpace full =
      keelson::linearize::linearize(model, keelson::linearize::trim(model, op));
  keelson::lti::StateSpace g = keelson::linearize::subsystem(full, "diving");
  g.C = MatrixXd::Zero(1, 4);
  g.C(0, 3) = 1.0;  // z
  g.D = MatrixXd::Zero(1, 1);
  g.outputs = {"z"};
  return g;
}

void BM_MixsynRemusDiving(benchmark::State& state) {
  namespace syn = keelson::synthesis;
  const keelson::lti::StateSpace G = remus_depth_plant();
  const keelson::lti::StateSpace Ws = syn::performance_weight(2.0, 0.2, 1e-4, 2);
  const keelson::lti::StateSpace Wt = syn::complementary_weight(2.0, 5.0, 1e-2, 2);
  const keelson::lti::StateSpace Wu = syn::effort_weight(10.0);
  syn::HinfOptions options;
  options.plant_pole_shift = 1e-4;  // z is an integrator (assumption A4, hinf.hpp)
  for (auto _ : state) benchmark::DoNotOptimize(syn::mixsyn(G, &Ws, &Wu, &Wt, options));
  state.counters["augmented_order"] =
      static_cast<double>(G.num_states() + Ws.num_states() + Wt.num_states());
}
BENCHMARK(BM_MixsynRemusDiving)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
