// Time per sample of exported controllers (issue 9) against the library reference: the REMUS 100
// depth controller of tests/export/ (discrete LQR with integral action, 4 measurements, 1 state,
// observer anti-windup), generated code in double and float, and keelson::exporting's Eigen
// StateSpaceController. Inputs vary every call (a slow sine with saturation) so nothing folds.
#include <cmath>

#include <benchmark/benchmark.h>

#include "../tests/export/generated/remus_depth.hpp"
#include "keelson/export/export.hpp"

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

}  // namespace

BENCHMARK_MAIN();
