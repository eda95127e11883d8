"""Expected numbers shared by the sensitivity tests."""

from __future__ import annotations

import numpy as np

import mothbem as mb


def linear_shares(moth, kin, aero, ranges, outputs, **kw):
    """The variance shares of outputs linear and additive in coefficients (the forces and the
    moment are: the model is linear in each of them), from two mb.evaluate calls each: a
    uniform range of width w gives variance slope^2 w^2 / 12."""
    g = mb.Constants().g

    def out(a):
        r = mb.evaluate(moth, kin, aerodynamics=a, **kw)
        f, m = r.force_mean, r.moment_mean
        y = {"Fz_over_mg": f[2] / (moth.body.mass * g), "My_Nm": m[1], "eps1": r.residuals[0]}
        return np.array([y[o] for o in outputs])

    base = {k: aero.coefficients()[k] for k in ranges}
    spread = np.array(
        [
            out(aero.with_coefficients({**base, k: hi}))
            - out(aero.with_coefficients({**base, k: lo}))
            for k, (lo, hi) in ranges.items()
        ]
    ).T  # slope x width, (outputs, parameters)
    return spread**2 / (spread**2).sum(axis=1, keepdims=True)
