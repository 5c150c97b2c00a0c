"""Vertical load, rim bottoming and tire radii: equations (8)-(13) and "Wheel Bottoming".

Works on numpy arrays and on Python floats alike (the curves are evaluated from their
piecewise-polynomial coefficients, without scipy call overhead). Choices: docs/decisions.md.
"""
from __future__ import annotations

import bisect
import math

import numpy as np
from scipy.interpolate import CubicSpline

from .params import TireParams, flag
from .transient import relax


class Curve:
    """A load curve y(x): cubic (natural spline) or linear between the points, and a
    straight-line extension with the end slope outside them."""

    def __init__(self, table: np.ndarray, cubic: bool):
        x, y = np.asarray(table[:, 0], float), np.asarray(table[:, 1], float)
        self.x = x
        if cubic and len(x) >= 3:
            sp = CubicSpline(x, y, bc_type="natural")
            self.c = sp.c.T.copy()                      # (n-1, 4): c3 dx^3 + c2 dx^2 + c1 dx + c0
            d = sp.derivative()
            slope0, slope1 = float(d(x[0])), float(d(x[-1]))
        else:
            slope = np.diff(y) / np.diff(x)
            self.c = np.column_stack([np.zeros_like(slope), np.zeros_like(slope), slope, y[:-1]])
            slope0, slope1 = float(slope[0]), float(slope[-1])
        self.x0, self.y0, self.s0 = float(x[0]), float(y[0]), slope0
        self.x1, self.y1, self.s1 = float(x[-1]), float(y[-1]), slope1
        self._xl = [float(v) for v in x]
        self._cl = [tuple(float(v) for v in row) for row in self.c]

    def __call__(self, xq):
        if isinstance(xq, float):
            return self._scalar(xq)
        xq = np.asarray(xq, float)
        i = np.clip(np.searchsorted(self.x, xq, side="right") - 1, 0, len(self.x) - 2)
        dx = xq - self.x[i]
        c = self.c[i]
        inside = ((c[..., 0] * dx + c[..., 1]) * dx + c[..., 2]) * dx + c[..., 3]
        return np.where(xq < self.x0, self.y0 + self.s0 * (xq - self.x0),
                        np.where(xq > self.x1, self.y1 + self.s1 * (xq - self.x1), inside))

    def _scalar(self, xq: float) -> float:
        if xq < self.x0:
            return self.y0 + self.s0 * (xq - self.x0)
        if xq > self.x1:
            return self.y1 + self.s1 * (xq - self.x1)
        i = min(max(bisect.bisect_right(self._xl, xq) - 1, 0), len(self._xl) - 2)
        c3, c2, c1, c0 = self._cl[i]
        dx = xq - self._xl[i]
        return ((c3 * dx + c2) * dx + c1) * dx + c0


class Vertical:
    """Vertical force and radii of one tire (parameter set) for arrays or floats."""

    def __init__(self, tp: TireParams):
        P = tp.p
        self.P = P
        self.load_eq8 = tp.load_eq8
        self.deflection_curve = Curve(tp.deflection_curve, cubic=True) if tp.deflection_curve is not None else None
        self.bottoming_curve = Curve(tp.bottoming_curve, cubic=False) if tp.bottoming_curve is not None else None
        rb = P.get("BOTTOMING_RADIUS", 0.0) or P.get("RIM_RADIUS", 0.0)
        self.bottoming_radius = rb if (rb > 0.0 and self.bottoming_curve is not None) else 0.0
        self.width = P.get("WIDTH", 0.0)
        # Maxwell element (non-rolling vertical stiffness and damping): a spring k in series
        # with a damper c, in parallel with the tire's own spring and damper
        tir = tp.tir
        k, c = P.get("DYNAMIC_STIFFNESS", 0.0), P.get("DYNAMIC_DAMPING", 0.0)
        on = tir is not None and flag(tir.get("USE_DYNAMIC_STIFFNESS"))
        self.maxwell = (k, c) if (on and k > 0.0 and c > 0.0) else None

    def maxwell_force(self, F, rho_dot_prev, rho_dot, dt):
        """Force of the Maxwell element after dt: dF/dt = k rho_dot - (k/c) F, rho_dot
        varying linearly over the step (exact)."""
        k, c = self.maxwell
        return relax(F, k / c, k * rho_dot_prev, k * rho_dot, dt)

    def free_radius(self, Omega):
        """(9) R0 [qRE0 + qV1 (Omega R0 / V0)^2]: unloaded radius grown by rotation."""
        P = self.P
        R0 = P["UNLOADED_RADIUS"]
        w = Omega * R0 / P["LONGVL"]
        return R0 * (P["QRE0"] + P["QV1"] * w * w)

    def deflection(self, Rl, Omega):
        """(9) rho = R_Omega - R_l (negative: the tire does not touch the road)."""
        return self.free_radius(Omega) - Rl

    def tire_load(self, rho, rho_dot, Omega, Fx, Fy, gamma, dpi=0.0):
        """(8), the linear Cz fallback, or the deflection-load curve; >= 0, 0 for rho <= 0."""
        P = self.P
        if self.deflection_curve is not None:
            Fs = P["LCZ"] * self.deflection_curve(rho)
        elif self.load_eq8:
            R0, Fz0 = P["UNLOADED_RADIUS"], P["FNOMIN"]
            r = rho / R0
            fx, fy = P["QFCX1"] * Fx / Fz0, P["QFCY1"] * Fy / Fz0
            Fs = ((P["QRE0"] + P["QV2"] * abs(Omega) * R0 / P["LONGVL"] - fx * fx - fy * fy
                   + P["QFCG1"] * gamma * gamma)
                  * (P["QFZ1"] * r + P["QFZ2"] * r * r + P["QFZ3"] * gamma * gamma * r)
                  * (1.0 + P["QPFZ1"] * dpi) * P["LCZ"] * Fz0)                        # (8)
        else:
            Fs = P["VERTICAL_STIFFNESS"] * rho * P["LCZ"]
        F = Fs + P["VERTICAL_DAMPING"] * rho_dot
        if isinstance(F, float):
            return F if (rho > 0.0 and F > 0.0) else 0.0
        return np.where((rho > 0.0) & (F > 0.0), F, 0.0)

    def bottoming(self, rho, gamma):
        """Rim contact: (Fz_rim, Mx_rim). Fz_rim adds to the reported load only; its
        moment Mx_rim = -sgn(gamma) S_rim Fz_rim (decisions.md: sign and min/max repair)."""
        if self.bottoming_radius <= 0.0:
            return (0.0, 0.0) if isinstance(rho, float) else (np.zeros_like(rho), np.zeros_like(rho))
        if isinstance(rho, float):
            return self._bottoming_scalar(rho, gamma)
        w = self.width
        h = rho - (self.P["UNLOADED_RADIUS"] - self.bottoming_radius)
        tg = np.abs(np.tan(gamma))
        e = 0.5 * w * tg
        full = h >= e
        edge = ~full & (h + e > 0.0)
        tg_s = np.where(tg > 0.0, tg, 1.0)
        h_s = np.where(h > 0.0, h, 1.0)
        delta = h + e
        pen = np.where(full, h, np.where(edge, delta * delta / (2.0 * w * tg_s), 0.0))
        S = np.where(full, w * w * tg / (12.0 * h_s),
                     np.where(edge, 0.5 * w - np.minimum(w, delta / tg_s) / 3.0, 0.0))
        F = np.where(pen > 0.0, np.maximum(self.bottoming_curve(pen), 0.0), 0.0)
        return F, -np.sign(gamma) * S * F

    def _bottoming_scalar(self, rho: float, gamma: float):
        w = self.width
        h = rho - (self.P["UNLOADED_RADIUS"] - self.bottoming_radius)
        tg = abs(math.tan(gamma))
        e = 0.5 * w * tg
        if h >= e and h > 0.0:
            pen, S = h, w * w * tg / (12.0 * h)
        elif h + e > 0.0 and tg > 0.0:
            delta = h + e
            pen, S = delta * delta / (2.0 * w * tg), 0.5 * w - min(w, delta / tg) / 3.0
        else:
            return 0.0, 0.0
        F = max(self.bottoming_curve(pen), 0.0)
        return F, -math.copysign(1.0, gamma) * S * F if gamma != 0.0 else 0.0

    def effective_rolling_radius(self, rho, Omega):
        """(11)-(13) Re = R_Omega - rho_Fz0 [D arctan(B rho_d) + F rho_d]."""
        P = self.P
        rho_fz0 = P["FNOMIN"] / (P["VERTICAL_STIFFNESS"] * P["LCZ"])               # (12)
        rho_d = rho / rho_fz0                                                        # (13)
        if isinstance(rho_d, float):
            atan = math.atan(P["BREFF"] * rho_d)
        else:
            atan = np.arctan(P["BREFF"] * rho_d)
        return self.free_radius(Omega) - rho_fz0 * (P["DREFF"] * atan + P["FREFF"] * rho_d)
