"""Riccati, LQR, Kalman and H-infinity synthesis through the module, against scipy.linalg's
Riccati solvers and a frequency sweep by scipy.signal. Cost: about 1 s."""

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

import keelson

A = np.array([[0.0, 1.0, 0.0], [0.0, -0.5, 1.0], [2.0, 0.0, -4.0]])  # unstable: a pole > 0
B = np.array([[0.0], [0.0], [1.0]])
C = np.array([[1.0, 0.0, 0.0]])
Q = np.diag([10.0, 1.0, 0.1])
R = np.array([[0.5]])


def test_care_equals_scipy_solve_continuous_are():
    sol = keelson.care(A, B, Q, R)
    X = scipy.linalg.solve_continuous_are(A, B, Q, R)
    np.testing.assert_allclose(sol.X, X, rtol=1e-10)
    np.testing.assert_allclose(sol.K, np.linalg.solve(R, B.T @ X), rtol=1e-10)
    assert np.all(np.linalg.eigvals(A - B @ sol.K).real < 0)


def test_care_with_cross_term_equals_scipy():
    S = np.array([[0.3], [0.0], [0.1]])
    X = scipy.linalg.solve_continuous_are(A, B, Q, R, s=S)
    np.testing.assert_allclose(keelson.care(A, B, Q, R, S).X, X, rtol=1e-10)


def test_dare_equals_scipy_solve_discrete_are():
    Ad, Bd, *_ = scipy.signal.cont2discrete((A, B, C, np.zeros((1, 1))), 0.1)
    X = scipy.linalg.solve_discrete_are(Ad, Bd, Q, R)
    np.testing.assert_allclose(keelson.dare(Ad, Bd, Q, R).X, X, rtol=1e-10)


def test_lqr_equals_scipy_and_lqe_is_its_dual():
    G = keelson.ss(A, B, C, [[0.0]])
    design = keelson.lqr(G, Q, R)
    X = scipy.linalg.solve_continuous_are(A, B, Q, R)
    np.testing.assert_allclose(design.K, np.linalg.solve(R, B.T @ X), rtol=1e-10)
    np.testing.assert_allclose(np.sort_complex(design.closed_loop_poles),
                               np.sort_complex(np.linalg.eigvals(A - B @ design.K)), rtol=1e-9)
    Qn, Rn = np.array([[2.0]]), np.array([[0.01]])
    kf = keelson.lqe(G, B, Qn, Rn)
    P = scipy.linalg.solve_continuous_are(A.T, C.T, B @ Qn @ B.T, Rn)
    np.testing.assert_allclose(kf.P, P, rtol=1e-9)
    np.testing.assert_allclose(kf.L, P @ C.T @ np.linalg.inv(Rn), rtol=1e-9)
    # The LQG controller's closed loop has the poles of A - BK and A - LC (separation).
    K = keelson.lqg(G, design.K, kf.L)
    loop = keelson.feedback(G, K, +1)
    expected = np.concatenate([np.linalg.eigvals(A - B @ design.K),
                               np.linalg.eigvals(A - kf.L @ C)])
    np.testing.assert_allclose(np.sort_complex(keelson.poles(loop)), np.sort_complex(expected),
                               rtol=1e-7)


def test_an_unstabilisable_plant_is_a_numerical_error():
    A2 = np.diag([1.0, -1.0])
    B2 = np.array([[0.0], [1.0]])  # the unstable mode is not reachable
    with pytest.raises(keelson.NumericalError) as e:
        keelson.care(A2, B2, np.eye(2), np.eye(1))
    assert e.value.exit_code == 1 and isinstance(e.value, ArithmeticError)
    assert not isinstance(e.value, ValueError)


def test_mixsyn_gamma_equals_a_scipy_sweep_of_its_closed_loop():
    # G = 1/(s (s + 1)) shifted off the axis, W_S from the specification, constant W_U.
    G = keelson.ss([1.0], [1.0, 1.0, 0.0])
    Ws = keelson.performance_weight(2.0, 0.3, 1e-3)
    Wu = keelson.ss([], [], [], [[0.1]])
    design = keelson.mixsyn(G, Ws=Ws, Wu=Wu, plant_pole_shift=1e-4)
    assert design.gamma > 0 and np.all(keelson.poles(design.closed_loop).real < 0)
    # Independent: |Ws S| and |Wu K S| from scipy's responses of G, K and Ws on a dense grid.
    w = np.logspace(-4, 3, 4000)
    resp = {}
    for name, sys in (("G", G), ("K", design.controller), ("Ws", Ws)):
        _, resp[name] = scipy.signal.freqresp(scipy.signal.lti(sys.A, sys.B, sys.C, sys.D), w)
    S = 1 / (1 + resp["G"] * resp["K"])
    sweep = np.max(np.sqrt(np.abs(resp["Ws"] * S) ** 2 + np.abs(0.1 * resp["K"] * S) ** 2))
    np.testing.assert_allclose(design.gamma, sweep, rtol=2e-3)
