"""keelson: optimisation and control design for marine craft (docs/python.md).

The compiled core (keelson._keelson) binds the C++ libraries; this package re-exports it and adds
the conveniences of numpy (``ss`` from matrices or polynomials, ``freqresp``). Units are SI
(angles in rad, frequencies in rad/s, times in s) and the vehicle's own input units (REMUS 100's
propeller speed ``n`` in rpm).

    import numpy as np, keelson
    remus = keelson.Vehicle("remus100")
    trim = remus.trim(speed=1.5, depth=10.0)            # keelson.NumericalError if unreachable
    diving = keelson.subsystem(remus.linearize(trim), "diving")
    design = keelson.lqr(diving, np.diag([1, 1, 1, 0.1]), np.eye(1))

Errors: keelson.InputError (a ValueError, with ``file``, ``line``, ``field``) for bad input,
keelson.NumericalError (an ArithmeticError) for failures of the numerics; both are keelson.Error
with the command's ``exit_code``.
"""

import numpy as _np

from ._keelson import *  # noqa: F401,F403  (the bindings, documented on each object)
from ._keelson import StateSpace, TransferFunction, bode, ss_tf

__all__ = [name for name in dir() if not name.startswith("_")]
__all__ += ["ss", "freqresp"]


def _matrix(value):
    """A float64 matrix from a scalar, a list or an array (a vector is one row)."""
    return _np.atleast_2d(_np.asarray(value, dtype=float))


def ss(*args, Ts=0.0, states=(), inputs=(), outputs=()):
    """A keelson.StateSpace from (A, B, C, D), from (num, den) in descending powers of s
    (z when Ts > 0 [s]), or from a keelson.TransferFunction.

    Names default to x1.., u1.., y1..; an empty A (n = 0) is a static gain D.
    """
    if len(args) == 1 and isinstance(args[0], TransferFunction):
        return ss_tf(args[0])
    if len(args) == 2:
        num = _np.atleast_1d(_np.asarray(args[0], dtype=float))
        den = _np.atleast_1d(_np.asarray(args[1], dtype=float))
        return ss_tf(TransferFunction(num, den, Ts))
    if len(args) != 4:
        raise TypeError("ss(A, B, C, D), ss(num, den) or ss(TransferFunction)")
    A, B, C, D = (_matrix(a) for a in args)
    n = A.shape[0] if A.size else 0
    if n == 0:  # a static gain: B and C with no state rows / columns
        A = _np.zeros((0, 0))
        B = _np.zeros((0, D.shape[1]))
        C = _np.zeros((D.shape[0], 0))
    return StateSpace(A, B, C, D, Ts, list(states), list(inputs), list(outputs))


def freqresp(sys, w):
    """G(jw) (discrete: G(exp(j w Ts))) at the frequencies w [rad/s]: a complex array of shape
    (len(w), outputs, inputs)."""
    return bode(sys, _np.atleast_1d(_np.asarray(w, dtype=float)).tolist())["response"]
