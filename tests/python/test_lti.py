"""The LTI toolbox through the module, against scipy.signal and closed forms computed here.
Cost: under 1 s."""

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

import keelson

# A lightly damped oscillator with a lag: 2 inputs, 2 outputs, stable, with D != 0.
A = np.array([[0.0, 1.0, 0.0], [-4.0, -0.4, 0.5], [0.0, 0.0, -3.0]])
B = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 2.0]])
C = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 1.0]])
D = np.array([[0.0, 0.0], [0.1, 0.0]])


def plant():
    return keelson.ss(A, B, C, D, states=["p", "v", "l"], inputs=["f", "g"], outputs=["p", "s"])


def test_state_space_keeps_matrices_and_names():
    G = plant()
    np.testing.assert_array_equal(G.A, A)
    np.testing.assert_array_equal(G.D, D)
    assert (G.states, G.inputs, G.outputs, G.Ts) == (["p", "v", "l"], ["f", "g"], ["p", "s"], 0.0)
    assert keelson.ss(A, B, C, D).inputs == ["u1", "u2"]
    back = keelson.StateSpace.from_json(G.to_json())
    np.testing.assert_array_equal(back.B, B)
    assert back.outputs == G.outputs


def test_mismatched_matrices_are_input_errors():
    with pytest.raises(keelson.InputError) as e:
        keelson.ss(A, B[:2], C, D)
    assert isinstance(e.value, ValueError) and e.value.exit_code == 2
    assert "B" in str(e.value)


@pytest.mark.parametrize("method,scipy_method", [("zoh", "zoh"), ("foh", "foh"),
                                                 ("tustin", "bilinear")])
def test_c2d_equals_scipy_cont2discrete(method, scipy_method):
    Ts = 0.1
    Gd = keelson.c2d(plant(), Ts, method)
    Ad, Bd, Cd, Dd, _ = scipy.signal.cont2discrete((A, B, C, D), Ts, method=scipy_method)
    # The realisations may differ (foh, tustin): compare the transfer functions on the circle.
    w = np.linspace(0.01, np.pi / Ts * 0.99, 50)
    G = keelson.freqresp(Gd, w)
    for i in range(2):
        for j in range(2):
            siso = scipy.signal.dlti(Ad, Bd[:, [j]], Cd[[i]], Dd[i, j], dt=Ts)
            _, H = scipy.signal.dfreqresp(siso, w * Ts)
            np.testing.assert_allclose(G[:, i, j], H, rtol=1e-10, atol=1e-12)
    if method == "zoh":  # same realisation: the matrix exponential itself
        np.testing.assert_allclose(Gd.A, Ad, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(Gd.B, Bd, rtol=1e-12, atol=1e-14)
    assert Gd.Ts == Ts


def test_freqresp_equals_scipy_freqresp():
    w = np.logspace(-2, 2, 40)
    G = keelson.freqresp(plant(), w)
    assert G.shape == (40, 2, 2)
    for j in range(2):
        for i in range(2):
            _, H = scipy.signal.freqresp(scipy.signal.lti(A, B[:, [j]], C[[i]], D[i, j]), w)
            np.testing.assert_allclose(G[:, i, j], H, rtol=1e-11, atol=1e-13)
    bode = keelson.bode(plant(), w.tolist())
    np.testing.assert_allclose(bode["magnitude"], np.abs(G), rtol=1e-14)


def test_poles_zeros_dcgain_against_closed_forms():
    G = plant()
    np.testing.assert_allclose(np.sort_complex(keelson.poles(G)),
                               np.sort_complex(np.linalg.eigvals(A)), rtol=1e-12)
    np.testing.assert_allclose(keelson.dcgain(G), D - C @ np.linalg.solve(A, B), rtol=1e-12)
    # (s + 3) / ((s + 1)(s + 2)): one zero at -3; minreal of (s + 1)/((s + 1)(s + 2)) is 1/(s + 2).
    H = keelson.ss([1.0, 3.0], [1.0, 3.0, 2.0])
    np.testing.assert_allclose(keelson.zeros(H), [-3.0], rtol=1e-12)
    R = keelson.minreal(keelson.ss([1.0, 1.0], [1.0, 3.0, 2.0]))
    assert R.num_states == 1
    np.testing.assert_allclose(keelson.poles(R), [-2.0], rtol=1e-10)


def test_norms_against_closed_forms():
    # 1/(s^2 + 2 zeta wn s + wn^2): peak 1/(2 zeta sqrt(1 - zeta^2)) / wn^2 at wn sqrt(1 - 2 zeta^2).
    zeta, wn = 0.1, 2.0
    G = keelson.ss([1.0], [1.0, 2 * zeta * wn, wn**2])
    value, peak = keelson.hinfnorm(G)
    np.testing.assert_allclose(value, 1 / (2 * zeta * np.sqrt(1 - zeta**2)) / wn**2, rtol=1e-8)
    np.testing.assert_allclose(peak, wn * np.sqrt(1 - 2 * zeta**2), rtol=1e-6)
    # ||1/(s + a)||_2 = 1/sqrt(2a).
    np.testing.assert_allclose(keelson.h2norm(keelson.ss([1.0], [1.0, 5.0])), 1 / np.sqrt(10),
                               rtol=1e-12)
    with pytest.raises(keelson.NumericalError):
        keelson.hinfnorm(keelson.ss([1.0], [1.0, -1.0]))


def test_step_equals_the_closed_form():
    t, y = keelson.step(keelson.ss([2.0], [5.0, 1.0]), 20.0, 201)
    np.testing.assert_allclose(y[:, 0, 0], 2 * (1 - np.exp(-np.asarray(t) / 5)), atol=1e-12)


def test_tf_round_trip_and_interconnections():
    G = keelson.ss([2.0], [5.0, 1.0])
    tf = keelson.tf(G).g[0][0]
    for s_ in (0.0, 1j, 3 + 2j):
        np.testing.assert_allclose(np.polyval(tf.num, s_) / np.polyval(tf.den, s_),
                                   2 / (5 * s_ + 1), rtol=1e-12)
    # Unity negative feedback of 2/(5s + 1): 2/(5s + 3), DC gain 2/3, pole -0.6.
    T = keelson.feedback(G, keelson.ss([], [], [], [[1.0]]))
    np.testing.assert_allclose(keelson.dcgain(T), [[2 / 3]], rtol=1e-12)
    np.testing.assert_allclose(keelson.poles(T), [-0.6], rtol=1e-12)


def test_discrete_lyapunov_free_gramian_oracle():
    # h2norm of a discrete model against scipy's discrete Lyapunov solution.
    Gd = keelson.c2d(plant(), 0.2, "zoh")
    Wc = scipy.linalg.solve_discrete_lyapunov(Gd.A, Gd.B @ Gd.B.T)
    ref = np.sqrt(np.trace(Gd.C @ Wc @ Gd.C.T + Gd.D @ Gd.D.T))
    np.testing.assert_allclose(keelson.h2norm(Gd), ref, rtol=1e-9)
