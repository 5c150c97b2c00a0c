"""Transient tire states and their local solver (scalar, one wheel at a time).

Linear transient model (USE_MODE 11-15), equations (121)-(139), written for the physical
carcass deflections u, v so that the states stay continuous through standstill and reversing:

    du/dt + (|Vx| / sigma_kappa) u = -Vsx        (129) with kappa' = u / sigma_kappa (130)
    dv/dt + (|Vx| / sigma_alpha) v =  Vsy        (128) with alpha' = atan(v / sigma_alpha) (127)

(ISO signs: tan(alpha) = Vsy/|Vx| (4); the book's z-down form has -Vsy.)

At standstill these equations have no damping (the carcass is a pure spring), so a wheel on
the tire would oscillate for ever. Below VXLOW the practical slips get a low-speed damping
term (after Pacejka's low-speed treatment of the relaxation model): the carcass dampers
KX, KY of the contact-mass parameters act on the slip velocities, kappa' -= f KX/Kx Vsx,
alpha' += f KY/|Ky| Vsy with f = (1 + cos(pi |Vx| / VXLOW)) / 2. The force is then about
-KX Vsx, -KY Vsy; it vanishes when the tire stands still, so it adds no drift. For Vx < 0 the model
is evaluated as the mirror image of forward rolling (docs/decisions.md), so kappa' = sgn(Vx) u /
sigma_kappa. Each step integrates these linear ODEs exactly over dt for inputs that vary
linearly from the previous message's values to the new ones (first-order hold; exponential
integrator): unconditionally stable for any dt, exact for constant and ramp inputs, and free of
the dt/2 lag a zero-order hold would add.
"""
from __future__ import annotations

import math

SIGMA_MIN = 1e-4     # [m] floor of a relaxation length (a file without PTX/PTY coefficients)


def relax(x: float, rate: float, f0: float, f1: float, dt: float) -> float:
    """Exact value after dt of dx/dt = -rate x + f(t), f linear from f0 to f1 (rate >= 0):
    x e^-z + dt [f0 phi1 + (f1 - f0)(1 - phi1)/z], z = rate dt, phi1 = (1 - e^-z)/z."""
    z = rate * dt
    if z < 1e-6:       # series: phi1 = 1 - z/2 + z^2/6, (1 - phi1)/z = 1/2 - z/6
        return x * (1.0 - z + 0.5 * z * z) + dt * (f0 * (1.0 - 0.5 * z) + (f1 - f0) * (0.5 - z / 6.0))
    e = math.exp(-z)
    phi1 = -math.expm1(-z) / z
    return x * e + dt * (f0 * phi1 + (f1 - f0) * (1.0 - phi1) / z)


class LinearState:
    """Carcass deflections u [m], v [m] of one wheel (linear transient model)."""

    __slots__ = ("u", "v", "drive")

    def __init__(self):
        self.u = 0.0
        self.v = 0.0
        self.drive = (0.0, 0.0)     # (-Vsx, Vsy) of the previous step

    def steady(self, Vx: float, Vsx: float, Vsy: float, sk: float, sa: float, v_min: float):
        """The states in equilibrium with the given slip velocities (zero at standstill)."""
        speed = abs(Vx)
        self.drive = (-Vsx, Vsy)
        if speed > v_min:
            self.u = -Vsx * sk / speed
            self.v = Vsy * sa / speed
        else:
            self.u = self.v = 0.0

    def advance(self, Vx: float, Vsx: float, Vsy: float, sk: float, sa: float, dt: float,
                low=(0.0, 0.0, 0.0)):
        """One local-solver step; returns the practical slips (kappa', alpha') and dv/dt."""
        sk, sa = max(sk, SIGMA_MIN), max(sa, SIGMA_MIN)
        speed = abs(Vx)
        v_old = self.v
        fu0, fv0 = self.drive
        self.u = relax(self.u, speed / sk, fu0, -Vsx, dt)
        self.v = relax(self.v, speed / sa, fv0, Vsy, dt)
        self.drive = (-Vsx, Vsy)
        return self.slips(Vx, sk, sa, Vsx, Vsy, low), (self.v - v_old) / dt if dt > 0.0 else 0.0

    def slips(self, Vx: float, sk: float, sa: float, Vsx: float = 0.0, Vsy: float = 0.0,
              low=(0.0, 0.0, 0.0)):
        """Practical slips (127), (130), mirrored for Vx < 0, with the low-speed damping;
        low = (VXLOW, KX/Kx, KY/|Ky|) [m/s, s/m, s/m]."""
        sgn = -1.0 if Vx < 0.0 else 1.0
        kappa = self.u / max(sk, SIGMA_MIN)
        alpha = math.atan(self.v / max(sa, SIGMA_MIN))
        speed, (vxlow, dkx, dky) = abs(Vx), low
        if speed < vxlow:
            f = 0.5 * (1.0 + math.cos(math.pi * speed / vxlow))
            kappa -= f * dkx * Vsx
            alpha += f * dky * Vsy
        return sgn * kappa, alpha

    def relax_to_zero(self):
        self.u = self.v = 0.0
        self.drive = (0.0, 0.0)
