"""Vehicles, simulation, trim and linearisation through the module. Oracles: the keelson command
(a separate program printing the library's derivative as JSON), scipy's solve_ivp on the
module's derivative (an independent integrator), central differences of the derivative, and
closed forms. Cost: about 3 s."""

import json
import subprocess

import numpy as np
import pytest
import scipy.integrate

import keelson


def test_builtins_and_names(remus):
    assert {"remus100", "otter", "kvlcc2-mmg"} <= set(keelson.vehicles())
    assert remus.name == "remus100"
    assert remus.states[:6] == ["u", "v", "w", "p", "q", "r"]
    assert remus.inputs == ["delta_s", "delta_r", "n"]
    assert remus.input_upper[2] == 2500.0  # rpm
    assert keelson.Vehicle.from_yaml(remus.yaml, "copy").yaml == remus.yaml


def test_derivative_equals_the_command(remus, cli):
    state = {"u": 1.5, "w": 0.1, "q": 0.02, "theta": 0.05}
    inputs = {"delta_s": 0.05, "n": 1200.0}
    out = subprocess.run([cli, "derivative", "remus100", "--state",
                          ",".join(f"{k}={v}" for k, v in state.items()), "--input",
                          ",".join(f"{k}={v}" for k, v in inputs.items()), "--json"],
                         check=True, capture_output=True, text=True).stdout
    ref = json.loads(out)
    assert ref["states"] == remus.states
    xdot = remus.derivative(remus.state(state), remus.input(inputs))
    assert isinstance(xdot, np.ndarray) and xdot.shape == (12,)
    np.testing.assert_allclose(xdot, ref["xdot"], rtol=1e-15, atol=0)


def test_derivative_refuses_wrong_sizes(remus):
    with pytest.raises(keelson.InputError, match="12 states and 3 inputs"):
        remus.derivative(np.zeros(11), np.zeros(3))
    with pytest.raises(keelson.InputError, match="nope"):
        remus.state({"nope": 1.0})


def test_simulate_has_named_columns_and_equals_solve_ivp(remus):
    x0 = remus.state({"u": 1.54})
    run = remus.simulate(x0, inputs={"n": 1500.0, "delta_r": 0.1}, t_final=20.0, dt=0.01)
    assert list(run)[:2] == ["t", "u"] and "cmd_delta_r" in run and "psi" in run
    assert run["t"].shape == (2001,) and run["t"][-1] == pytest.approx(20.0)
    np.testing.assert_array_equal(run["cmd_n"], 1500.0)
    u = remus.input({"n": 1500.0, "delta_r": 0.1})
    ref = scipy.integrate.solve_ivp(lambda t, x: remus.derivative(x, u), (0, 20.0), x0,
                                    method="DOP853", rtol=1e-11, atol=1e-12, t_eval=run["t"])
    # RK4 at h = 0.01 s against DOP853 at rtol 1e-11: the fast roll mode (p) differs by 4e-7.
    for i, name in enumerate(remus.states):
        np.testing.assert_allclose(run[name], ref.y[i], rtol=1e-7, atol=1e-6, err_msg=name)


def test_simulate_with_a_python_law_equals_the_schedule(remus):
    x0 = remus.state({"u": 1.54})
    steps = [("delta_r", 1.0, 0.1)]
    scheduled = remus.simulate(x0, inputs={"n": 1500.0}, steps=steps, t_final=3.0)
    law = lambda t, x: np.array([0.0, 0.1 if t >= 1.0 - 1e-9 else 0.0, 1500.0])  # noqa: E731
    called = remus.simulate(x0, law=law, t_final=3.0)
    for name in remus.states:
        np.testing.assert_allclose(called[name], scheduled[name], rtol=0, atol=1e-14)


def test_trim_is_an_equilibrium_and_linearize_equals_differences(remus):
    trim = remus.trim(speed=1.5, depth=10.0)
    assert trim.residual_norm < 1e-8
    xdot = remus.derivative(trim.x, trim.u)
    z = remus.states.index("z")
    assert np.max(np.abs(np.delete(xdot, [remus.states.index("x"), z]))) < 1e-8
    np.testing.assert_allclose(xdot[remus.states.index("x")], 1.5, rtol=1e-6)
    full = remus.linearize(trim)
    assert full.states == remus.states and full.inputs == remus.inputs
    # The linear model is the Jacobian of the model in the trim's (calm) environment.
    A_trim, B_trim = remus.jacobians(trim.x, trim.u)
    np.testing.assert_array_equal(full.A, A_trim)
    np.testing.assert_array_equal(full.B, B_trim)
    # Central differences (an independent oracle) at a generic point, where no velocity is 0
    # (the guarded |v| forms of the model are smooth, but bend within 1e-5 of zero).
    x = trim.x + np.array([0.1, 0.05, 0.04, 0.03, 0.02, 0.01, 0, 0, 0, 0.02, 0.03, 0.1])
    A, B = remus.jacobians(x, trim.u)
    A_fd = np.empty((12, 12))
    for j in range(12):
        h = 1e-6 * max(1.0, abs(x[j]))
        e = np.zeros(12)
        e[j] = h
        A_fd[:, j] = (remus.derivative(x + e, trim.u) - remus.derivative(x - e, trim.u)) / (2 * h)
    np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-7)
    diving = keelson.subsystem(full, "diving")
    assert diving.states == ["w", "q", "theta", "z"] and diving.inputs == ["delta_s"]


def test_trim_in_a_current_linearizes_in_that_current(remus):
    env = keelson.Environment(current_n=[-0.5, 0.0, 0.0])  # a head current
    trim = remus.trim(speed=1.5, depth=10.0, environment=env)
    np.testing.assert_allclose(trim.environment.current_n, [-0.5, 0.0, 0.0])
    A = remus.linearize(trim).A
    A_env, _ = remus.jacobians(trim.x, trim.u, env)
    np.testing.assert_allclose(A, A_env, rtol=1e-12)
    A_calm, _ = remus.jacobians(trim.x, trim.u)
    assert abs(A[0, 0] - A_calm[0, 0]) > 0.05  # the current matters (issue 21: -0.373 vs -0.249)


def test_an_unreachable_trim_is_a_numerical_error(remus):
    with pytest.raises(keelson.NumericalError) as e:
        remus.trim(speed=6.0, depth=10.0)
    assert e.value.exit_code == 1


def test_a_bad_vehicle_file_names_file_line_and_field(remus, tmp_path, source_dir):
    text = (source_dir / "modeling" / "vehicles" / "remus100.yaml").read_text()
    lines = text.splitlines()
    line = next(i for i, s in enumerate(lines) if s.strip().startswith("m: ")) + 1
    lines[line - 1] = "  m: ten"
    path = tmp_path / "bad.yaml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(keelson.InputError) as e:
        keelson.Vehicle(str(path))
    assert isinstance(e.value, ValueError)
    assert (e.value.file, e.value.line, e.value.field) == (str(path), line, "mass.m")
    assert str(e.value).startswith(f"{path}:{line}: mass.m: ")


def test_a_yaml_syntax_error_names_file_and_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: x\nmass: [1, 2\n")
    with pytest.raises(keelson.InputError) as e:
        keelson.Vehicle(str(path))
    assert e.value.file == str(path) and e.value.line is not None and e.value.field is None


def test_an_unknown_vehicle_is_an_input_error_without_a_place():
    with pytest.raises(keelson.InputError) as e:
        keelson.Vehicle("no-such-vehicle")
    assert (e.value.file, e.value.line, e.value.field) == (None, None, None)
    assert "remus100" in str(e.value)  # the message lists the built-ins


def test_a_law_with_the_wrong_number_of_inputs_is_refused(remus):
    with pytest.raises(keelson.InputError, match="returned 2 inputs, the vehicle has 3"):
        remus.simulate(remus.state({"u": 1.0}), law=lambda t, x: np.zeros(2), t_final=1.0)
    with pytest.raises(keelson.InputError, match="integrator"):
        remus.simulate(remus.state({"u": 1.0}), t_final=1.0, integrator="euler")
