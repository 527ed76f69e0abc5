"""Identification fits and export as functions (keelson.linear_regression, pmm_pure_sway,
pmm_pure_yaw, fit_nomoto, read_table, export_controller, export_allocation). Oracles computed
here: numpy's least squares and s^2 (A'A)^-1 on a linear-in-parameters case; the PMM derivatives
that generated closed-form force records; the Nomoto K, T that generated a yaw-rate record by the
exact ZOH recursion of a first-order lag (numpy), and `keelson identify` (method nomoto) of the
same record, noisy, as a CSV in degrees: its values and standard errors; the keelson command,
whose `keelson export` and `keelson export --allocation` of the same records must write the same
bytes. The output folder refuses a user's folder; bad input names its field. Cost: about 1 s."""

import json
import subprocess

import numpy as np
import pytest

import keelson

LQR_RECORD = {"type": "state_space", "Ts": 0.1, "states": [], "inputs": ["psi"],
              "outputs": ["delta_r"], "A": [], "B": [], "C": [], "D": [[-2.0]],
              "u_min": [-0.4], "u_max": [0.4]}


def test_linear_regression_is_numpys_least_squares():
    rng = np.random.default_rng(3)
    A = np.column_stack([rng.normal(size=60), rng.normal(size=60), np.ones(60)])
    b = A @ [2.0, -1.0, 0.3] + 0.01 * rng.normal(size=60)
    e = keelson.linear_regression(A, b, ["Y_v", "Y_r", "Y_0"])
    c, *_ = np.linalg.lstsq(A, b, rcond=None)
    r = b - A @ c
    cov = (r @ r) / (60 - 3) * np.linalg.inv(A.T @ A)
    assert e.names == ["Y_v", "Y_r", "Y_0"] and e.identifiable()
    assert np.allclose(e.values, c, rtol=1e-10)
    assert np.allclose(e.standard_errors, np.sqrt(np.diag(cov)), rtol=1e-8)
    assert np.allclose(e.covariance, cov, rtol=1e-8, atol=1e-14)
    assert e.observations == 60


def test_an_unidentifiable_column_is_named():
    A = np.column_stack([np.arange(10.0), 2 * np.arange(10.0)])
    e = keelson.linear_regression(A, np.arange(10.0), ["a", "b"])
    assert not e.identifiable() and set(e.unidentifiable) == {"a", "b"}
    assert np.all(np.isinf(e.standard_errors))
    with pytest.raises(keelson.InputError, match="loss must be one of none, huber, cauchy, got"):
        keelson.linear_regression(A, np.arange(10.0), ["a", "b"], loss="l1")


def test_pmm_derivatives_from_closed_form_records():
    w, y0, psi0 = 0.8, 0.05, 0.1  # rad/s, m, rad
    t = np.linspace(0.0, 3 * 2 * np.pi / w, 3001)  # three whole periods
    v, v_dot = -y0 * w * np.cos(w * t), y0 * w**2 * np.sin(w * t)
    sway = keelson.pmm_pure_sway(t, -300.0 * v - 40.0 * v_dot, -20.0 * v - 5.0 * v_dot, y0, w)
    assert (sway.Y_v, sway.Y_vdot, sway.N_v, sway.N_vdot) == pytest.approx(
        (-300.0, -40.0, -20.0, -5.0), rel=1e-5)
    r, r_dot = psi0 * w * np.cos(w * t), -psi0 * w**2 * np.sin(w * t)
    yaw = keelson.pmm_pure_yaw(t, 30.0 * r - 4.0 * r_dot, -90.0 * r - 12.0 * r_dot, psi0, w)
    assert (yaw.Y_r, yaw.Y_rdot, yaw.N_r, yaw.N_rdot) == pytest.approx(
        (30.0, -4.0, -90.0, -12.0), rel=1e-5)


NOMOTO_SPEC = """vehicle: remus100
method: nomoto
start: [0.05, 5.0]
data:
  - file: zigzag.csv
    time: t
    columns:
      t: {column: time}
      delta_r: {column: rudder_deg, unit: deg}
      r: {column: yaw_rate_deg_s, unit: deg/s}
"""


def zigzag(K, T, dt, samples):
    """Rudder +-10 deg switched every 40 s and the yaw rate of T r_dot + r = K delta by its exact
    ZOH recursion r+ = a r + K (1 - a) delta, a = exp(-dt/T)."""
    delta = np.radians(10.0) * np.sign(np.sin(2 * np.pi * np.arange(samples) * dt / 80.0) + 1e-9)
    a = np.exp(-dt / T)
    r = np.zeros(samples)
    for k in range(samples - 1):
        r[k + 1] = a * r[k] + K * (1 - a) * delta[k]
    return delta, r


def test_fit_nomoto_recovers_the_generating_model():
    K, T, dt = 0.08, 12.0, 0.5  # 1/s, s, s
    delta, r = zigzag(K, T, dt, 600)
    e = keelson.fit_nomoto([(dt, delta, r)], [0.05, 5.0])
    assert e.names == ["K", "T"]
    assert e.values == pytest.approx([K, T], rel=1e-6)
    assert e.residual_rms < 1e-8


def test_nomoto_from_a_log_in_degrees_as_keelson_identify(cli, tmp_path):
    dt = 0.5
    delta, r = zigzag(0.08, 12.0, dt, 600)
    r += np.random.default_rng(7).normal(0.0, 1e-4, 600)  # rad/s: a gyro's noise
    log = tmp_path / "zigzag.csv"
    np.savetxt(log, np.column_stack([np.arange(600) * dt, np.degrees(delta), np.degrees(r)]),
               delimiter=",", header="time,rudder_deg,yaw_rate_deg_s", comments="", fmt="%.17g")
    data = keelson.read_table(str(log), time="t", columns=[
        {"signal": "t", "column": "time"},
        {"signal": "delta_r", "column": "rudder_deg", "unit": "deg"},
        {"signal": "r", "column": "yaw_rate_deg_s", "unit": "deg/s"}])
    assert np.allclose(data["delta_r"], delta, rtol=1e-14) and np.allclose(data["r"], r, rtol=1e-14)
    e = keelson.fit_nomoto([(dt, data["delta_r"], data["r"])], [0.05, 5.0])
    (tmp_path / "spec.yaml").write_text(NOMOTO_SPEC)
    out = subprocess.run([cli, "identify", str(tmp_path / "spec.yaml"), "--json"], check=True,
                         capture_output=True, text=True).stdout
    reference = {c["name"]: c for c in json.loads(out)["coefficients"]}
    for name, value, se in zip(e.names, e.values, e.standard_errors):
        assert value == pytest.approx(reference[name]["value"], rel=1e-9)
        assert se == pytest.approx(reference[name]["standard_error"], rel=1e-6)
    # The independent oracle: the generating K, T. Gaussian noise of sigma = 1e-4 rad/s on r
    # gives the fit a residual RMS of sigma and standard errors sigma sqrt(diag (J'J)^-1); the
    # generating values lie within 4 of them (a 4-sigma bound: the fixed seed makes it a fixed
    # number, and a bias of the fit or of the unit conversion of 4 standard errors would fail).
    assert e.residual_rms == pytest.approx(1e-4, rel=0.1)
    for value, true, se in zip(e.values, [0.08, 12.0], e.standard_errors):
        assert 0.0 < se and abs(value - true) < 4.0 * se
    with pytest.raises(keelson.InputError, match="'yaw_rate'"):
        keelson.read_table(str(log), columns=[{"signal": "r", "column": "yaw_rate"}])
    with pytest.raises(keelson.InputError, match="columns: scale: cannot read 'two'"):
        keelson.read_table(str(log), columns=[{"signal": "r", "column": "time", "scale": "two"}])
    with pytest.raises(keelson.InputError, match="unknown key 'units'"):
        keelson.read_table(str(log), columns=[{"signal": "r", "units": "deg"}])
    with pytest.raises(keelson.InputError, match="needs a 'signal'"):
        keelson.read_table(str(log), columns=[{"column": "time"}])


def exported_by_cli(cli, args, out):
    subprocess.run([cli, "export", *args, "--out", str(out)], check=True, capture_output=True)
    return {p.name: p.read_bytes() for p in out.iterdir() if not p.name.startswith(".")}


def test_export_writes_the_bytes_of_keelson_export(cli, tmp_path):
    path = tmp_path / "K.json"
    path.write_text(json.dumps(LQR_RECORD))
    x = keelson.export_controller(LQR_RECORD, namespace="heading_k")
    assert x.names == ["heading_k.hpp", "heading_k_selftest.cpp", "heading_k_export.json"]
    assert x.report["kind"] and x.report["namespace"] == "heading_k"
    assert x.files == exported_by_cli(cli, [str(path), "--namespace", "heading_k"],
                                      tmp_path / "cli")
    assert keelson.export_controller(str(path), namespace="heading_k").files == x.files
    assert x.write(str(tmp_path / "py")) == []
    written = {p.name: p.read_bytes() for p in (tmp_path / "py").iterdir()}
    assert written.pop(".keelson-output.json")  # the output folder's marker
    assert written == x.files


def test_export_allocation_writes_the_bytes_of_keelson_export(cli, source_dir, tmp_path):
    files = [str(source_dir / "tests/export" / f"otter_lqr_{loop}_controller.json")
             for loop in ("speed", "heading")]
    x = keelson.export_allocation(files, namespace="otter_alloc")
    assert x.names == ["otter_alloc.hpp"] and x.report is None
    assert x.files == exported_by_cli(cli, [*files, "--allocation", "--namespace", "otter_alloc"],
                                      tmp_path / "cli")
    with pytest.raises(keelson.InputError, match="allocation"):
        keelson.export_allocation([LQR_RECORD])


def test_export_refuses_a_users_folder_and_bad_fields(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    x = keelson.export_controller(LQR_RECORD)
    with pytest.raises(keelson.InputError):
        x.write(str(mine))
    assert (mine / "notes.txt").read_text() == "keep" and len(list(mine.iterdir())) == 1
    with pytest.raises(keelson.InputError, match="record"):
        keelson.export_controller(dict(LQR_RECORD, D=[[1.0, 2.0]]))
    with pytest.raises(keelson.InputError, match="anti_windup must be"):
        keelson.export_controller(LQR_RECORD, anti_windup="clamp")
    with pytest.raises(keelson.InputError, match="discretisation must be tustin or zoh"):
        keelson.export_controller(LQR_RECORD, discretisation="euler")
    with pytest.raises(keelson.InputError, match="Ts must be a positive"):
        keelson.export_controller(LQR_RECORD, Ts=-0.1)
    # The export's messages name the keywords, not keelson export's flags (--Ts).
    with pytest.raises(keelson.InputError, match=r"Ts = 0.1\d* s; Ts 0.2\d* would need resampl"):
        keelson.export_controller(LQR_RECORD, Ts=0.2)
    with pytest.raises(keelson.InputError, match=r"give the sample time \(Ts\)"):
        keelson.export_controller(dict(LQR_RECORD, Ts=0.0))
    # Hanus needs D invertible: a strictly proper controller is refused, naming the keyword.
    proper = dict(LQR_RECORD, states=["x"], A=[[0.5]], B=[[1.0]], C=[[1.0]], D=[[0.0]])
    with pytest.raises(keelson.InputError, match="use anti_windup observer"):
        keelson.export_controller(proper, anti_windup="hanus")
    with pytest.raises(keelson.InputError, match="missing.json"):
        keelson.export_controller(str(tmp_path / "missing.json"))


def test_a_record_dict_with_numpy_and_inf_reads_as_its_json(tmp_path):
    unbounded = dict(LQR_RECORD, u_min=[None], u_max=[None])
    x = keelson.export_controller(unbounded)
    # -inf in u_min and inf in u_max are the null of an unbounded side; numpy arrays their lists.
    assert keelson.export_controller(dict(LQR_RECORD, u_min=[-np.inf], u_max=[float("inf")])).files \
        == x.files
    assert keelson.export_controller(dict(LQR_RECORD, D=np.array([[-2.0]]))).files == \
        keelson.export_controller(LQR_RECORD).files
    with pytest.raises(keelson.InputError, match=r"record: u_min\[0\]: inf is not a JSON number"):
        keelson.export_controller(dict(LQR_RECORD, u_min=[np.inf]))
    with pytest.raises(keelson.InputError, match="record: Ts: nan is not a JSON number"):
        keelson.export_controller(dict(LQR_RECORD, Ts=float("nan")))
    with pytest.raises(keelson.InputError, match="record: notes.when: a object is not a JSON"):
        keelson.export_controller(dict(LQR_RECORD, notes={"when": object()}))
