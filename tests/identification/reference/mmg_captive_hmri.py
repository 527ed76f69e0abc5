#!/usr/bin/env python3
"""Independent numpy transcription of the MMG captive regression (identification/mmg_captive.hpp)
on the HMRI KVLCC2 captive tests, the oracle of tests/identification/mmg_identification_test.cpp
(its printed numbers are committed there; the test never runs this).

Yasukawa, H., Yoshimura, Y. (2015), J. Mar. Sci. Technol. 20:37-52: with the rudder's own force
(R_X, R_Y) = (-F_N sin delta, -F_N cos delta) (eq. 17) and the thrust T measured,
  X = X_H(v') + (1 - t_R)(-F_N sin delta) + (1 - t_P) T,
  Y = Y_H(v') + (1 + a_H)(-F_N cos delta),
  N = N_H(v') + (x_R + a_H x'_H L)(-F_N cos delta),
and F_N = f_alpha 1/2 rho A_R U_R^2 sin(alpha_R) (eq. 18-26) with the published inflow parameters.
Particulars: identification/templates/kvlcc2-mmg-hsva.yaml (written out below). Written from the
equations, sharing no code with keelson.

Usage: /usr/bin/python3 tests/identification/reference/mmg_captive_hmri.py   (numpy 1.24)
"""
import csv
import math
import os

import numpy as np

RHO, L, d = 1000.0, 7.0, 0.455
D_P, H_R, A_R, x_P, x_R = 0.204, 0.345, 0.0539, -3.3862, -3.5
t_P, w_P0, k = 0.220, 0.40, (0.32318, -0.20863, -0.17023)
eps, kappa, l_R_, g_minus, g_plus = 1.09, 0.50, -0.710, 0.395, 0.640
eta = D_P / H_R

here = os.path.dirname(os.path.abspath(__file__))
path = os.path.join(here, "../../../../shared/data/kvlcc2/hmri_captive/captive.csv")
rows = list(csv.DictReader(open(path)))


def num(r, key):
    return float(r[key])


data = []
for r in rows:
    U = num(r, "Speed(m/s)")
    beta = math.radians(num(r, "beta(deg)"))
    delta = -math.radians(num(r, "delta(deg)"))  # MMG sign: positive to starboard
    n = num(r, "rps")
    qF = 0.5 * RHO * L**2 * U**2
    X, Y, N = num(r, "X'") * qF, num(r, "Y'") * qF, num(r, "N'") * qF * L
    RX, RY, T = num(r, "RX'") * qF, num(r, "RY'") * qF, num(r, "TX'") * qF
    u, v = U * math.cos(beta), -U * math.sin(beta)
    FN = -(RX * math.sin(delta) + RY * math.cos(delta))
    # The model's F_N per unit f_alpha (r = 0).
    w_P = w_P0 * math.exp(-4.0 * beta**2)
    u_P = u * (1 - w_P)
    J = u_P / (n * D_P)
    K_T = k[0] + k[1] * J + k[2] * J**2
    u_R = eps * u_P * math.sqrt(eta * (1 + kappa * (math.sqrt(1 + 8 * K_T / (math.pi * J**2)) - 1))
                                ** 2 + (1 - eta))
    gamma = g_plus if beta > 0 else g_minus
    v_R = U * gamma * beta
    FN1 = 0.5 * RHO * A_R * (u_R**2 + v_R**2) * math.sin(delta - math.atan2(v_R, u_R))
    q = 0.5 * RHO * L * d
    data.append(dict(U=U, v=v, delta=delta, X=X, Y=Y, N=N, FN=FN, T=T, FN1=FN1, q=q))


def regress(A, b, names):
    A, b = np.array(A), np.array(b)
    c, *_ = np.linalg.lstsq(A, b, rcond=None)
    res = b - A @ c
    s2 = res @ res / (len(b) - len(c))
    cov = s2 * np.linalg.inv(A.T @ A)
    for nm, val, se in zip(names, c, np.sqrt(np.diag(cov))):
        print(f"  {nm} = {val:.10g} +- {se:.4g}")
    return c, cov


print(f"{len(data)} samples")
# X: hull X_vv v^2, X_vvvv v^4/U^2 (R_0 fixed at 0.022) and t_R.
AX = [[s["q"] * s["v"]**2, s["q"] * s["v"]**4 / s["U"]**2, s["FN"] * math.sin(s["delta"])]
      for s in data]
bX = [s["X"] + 0.022 * s["q"] * s["U"]**2 - (1 - t_P) * s["T"] + s["FN"] * math.sin(s["delta"])
      for s in data]
print("X, t_R free:")
regress(AX, bX, ["X_vv", "X_vvvv", "t_R"])
# t_R fixed at the published 0.387 (the spec: the free fit above leaves [0, 1)).
bX0 = [s["X"] + 0.022 * s["q"] * s["U"]**2 - (1 - t_P) * s["T"]
       + (1 - 0.387) * s["FN"] * math.sin(s["delta"]) for s in data]
print("X, t_R = 0.387:")
regress([row[:2] for row in AX], bX0, ["X_vv", "X_vvvv"])
AY = [[s["q"] * s["v"] * s["U"], s["q"] * s["v"]**3 / s["U"], -s["FN"] * math.cos(s["delta"])]
      for s in data]
bY = [s["Y"] + s["FN"] * math.cos(s["delta"]) for s in data]
print("Y:")
cY, covY = regress(AY, bY, ["Y_v", "Y_vvv", "a_H"])
a_H = cY[2]
AN = [[s["q"] * L * s["v"] * s["U"], s["q"] * L * s["v"]**3 / s["U"],
       -s["FN"] * math.cos(s["delta"])] for s in data]
bN = [s["N"] - x_R * -s["FN"] * math.cos(s["delta"]) for s in data]
print("N:")
cN, covN = regress(AN, bN, ["N_v", "N_vvv", "a_H x_H L"])
x_H = cN[2] / (a_H * L)
se_xH = math.sqrt(covN[2, 2] / (a_H * L)**2 + (cN[2] / (a_H**2 * L))**2 * covY[2, 2])
print(f"  x_H_prime = {x_H:.10g} +- {se_xH:.4g}")
print("F_N:")
regress([[s["FN1"]] for s in data], [s["FN"] for s in data], ["f_alpha"])
