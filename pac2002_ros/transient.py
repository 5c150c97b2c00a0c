"""Transient tire states and their local solver (scalar, one wheel at a time).

Linear transient model (USE_MODE 11-15), equations (121)-(139), written for the physical
carcass deflections u, v so that the states stay continuous through standstill and reversing:

    du/dt + (|Vx| / sigma_kappa) u = -Vsx        (129) with kappa' = u / sigma_kappa (130)
    dv/dt + (|Vx| / sigma_alpha) v =  Vsy        (128) with alpha' = atan(v / sigma_alpha) (127)

(ISO signs: tan(alpha) = Vsy/|Vx| (4); the book's z-down form has -Vsy.) For Vx < 0 the model
is evaluated as the mirror image of forward rolling (docs/decisions.md), so kappa' = sgn(Vx) u /
sigma_kappa. Each step integrates these linear ODEs exactly over dt, with the inputs held at
the new step's values (exponential integrator): unconditionally stable and exact for constant
inputs, for any dt.
"""
from __future__ import annotations

import math

SIGMA_MIN = 1e-4     # [m] floor of a relaxation length (a file without PTX/PTY coefficients)


def relax(x: float, rate: float, drive: float, dt: float) -> float:
    """Exact value after dt of dx/dt = -rate x + drive (rate >= 0, drive constant)."""
    z = rate * dt
    if z < 1e-12:
        return x + drive * dt
    e = math.exp(-z)
    return x * e + drive * (-math.expm1(-z)) / rate


class LinearState:
    """Carcass deflections u [m], v [m] of one wheel (linear transient model)."""

    __slots__ = ("u", "v")

    def __init__(self):
        self.u = 0.0
        self.v = 0.0

    def steady(self, Vx: float, Vsx: float, Vsy: float, sk: float, sa: float, v_min: float):
        """The states in equilibrium with the given slip velocities (zero at standstill)."""
        speed = abs(Vx)
        if speed > v_min:
            self.u = -Vsx * sk / speed
            self.v = Vsy * sa / speed
        else:
            self.u = self.v = 0.0

    def advance(self, Vx: float, Vsx: float, Vsy: float, sk: float, sa: float, dt: float):
        """One local-solver step; returns the practical slips (kappa', alpha') and dv/dt."""
        sk, sa = max(sk, SIGMA_MIN), max(sa, SIGMA_MIN)
        speed = abs(Vx)
        v_old = self.v
        self.u = relax(self.u, speed / sk, -Vsx, dt)
        self.v = relax(self.v, speed / sa, Vsy, dt)
        return self.slips(Vx, sk, sa), (self.v - v_old) / dt if dt > 0.0 else 0.0

    def slips(self, Vx: float, sk: float, sa: float):
        sgn = -1.0 if Vx < 0.0 else 1.0
        return sgn * self.u / max(sk, SIGMA_MIN), math.atan(self.v / max(sa, SIGMA_MIN))

    def relax_to_zero(self):
        self.u = self.v = 0.0
