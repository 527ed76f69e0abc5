// Linearisation and trim cost (issue 3): one full Jacobian of REMUS 100 (12 states, 3 inputs) by
// automatic differentiation versus central differences, and one level-flight trim solve.
#include <benchmark/benchmark.h>

#include "keelson/linearize/linearization.hpp"
#include "keelson/linearize/trim.hpp"
#include "support/derivative_oracles.hpp"

namespace {

using namespace keelson;

struct Point {
  modeling::Model model = modeling::load_model("remus100");
  linearize::TrimResult trim = [this] {
    linearize::OperatingPoint op;
    op.speed = 1.5;
    return linearize::trim(model, op);
  }();
};

void BM_JacobianAutomaticDifferentiation(benchmark::State& state) {
  const Point p;
  for (auto _ : state) {
    const linearize::Jacobians J = linearize::jacobians(p.model, p.trim.x, p.trim.u);
    benchmark::DoNotOptimize(J.A.data());
  }
}
BENCHMARK(BM_JacobianAutomaticDifferentiation)->Unit(benchmark::kMicrosecond);

void BM_JacobianCentralDifferences(benchmark::State& state) {
  const Point p;
  for (auto _ : state) {
    const Eigen::MatrixXd J = testing::central_difference_jacobian(p.model, p.trim.x, p.trim.u);
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_JacobianCentralDifferences)->Unit(benchmark::kMicrosecond);

void BM_TrimLevelFlight(benchmark::State& state) {
  const modeling::Model model = modeling::load_model("remus100");
  linearize::OperatingPoint op;
  op.speed = 1.5;
  for (auto _ : state) {
    const linearize::TrimResult t = linearize::trim(model, op);
    benchmark::DoNotOptimize(t.x.data());
  }
}
BENCHMARK(BM_TrimLevelFlight)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
