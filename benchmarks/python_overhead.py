"""Call overhead of the Python module (issue 22, "Done means"): one REMUS 100 derivative and a
600 s RK4 simulation (dt = 0.01 s, 60 000 steps, n = 1500 rpm, a 0.1 rad rudder step at 10 s)
called from Python, beside the C++ figures of the same work in modeling_bench
(BM_RemusDerivativeDouble, BM_Remus600sRk4). Goals: under 2 us per derivative call, the
simulation within 5 % of C++.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_overhead.py
    build/benchmarks/modeling_bench --benchmark_filter='RemusDerivativeDouble|Remus600sRk4'

Prints the best of several repetitions in CPU time (time.process_time), as Google Benchmark
reports CPU time.
"""

import time

import numpy as np

import keelson


def best(f, repeat, number):
    """The smallest CPU time per call over `repeat` batches of `number` calls [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        for _ in range(number):
            f()
        times.append((time.process_time() - t0) / number)
    return min(times)


def main():
    remus = keelson.Vehicle("remus100")
    x = remus.state({"u": 1.5, "v": 0.1, "w": 0.05, "q": 0.02, "theta": 0.05})
    u = remus.input({"n": 1500.0, "delta_s": 0.05, "delta_r": -0.02})
    derivative = best(lambda: remus.derivative(x, u), repeat=7, number=100_000)
    x0 = remus.state({"u": 1.54})
    run = lambda: remus.simulate(x0, inputs={"n": 1500.0}, steps=[("delta_r", 10.0, 0.1)],  # noqa
                                 t_final=600.0, dt=0.01)
    simulation = best(run, repeat=7, number=1)
    assert np.isfinite(run()["psi"][-1])
    print(f"derivative (REMUS 100, double): {derivative * 1e9:.0f} ns per call")
    print(f"simulate 600 s RK4 dt 0.01 s:   {simulation * 1e3:.1f} ms per call")


if __name__ == "__main__":
    main()
