"""Steady-state evaluation: validity clipping, USE_MODE output selection, low speed, reverse.

`steady_state(tp, Fz, kappa, alpha, gamma, Vx, phi, pressure)` broadcasts numpy inputs and
returns a `SteadyState` of arrays (TYDEX W-axis, ISO, SI). `evaluate` is the one pipeline
behind it, for numpy arrays (xp.NP) and for Python floats (xp.SCALAR: a few points, and the
time-domain tire, where numpy's per-call overhead would dominate).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from . import magic_formula as mf
from .params import TireParams
from .xp import NP, SCALAR

OUTPUTS = ("Fx", "Fy", "Mx", "My", "Mz")
INTERMEDIATES = ("Kx", "Ky", "mux", "muy", "t", "Mzr", "sigma_kappa", "sigma_alpha")


@dataclass
class SteadyState:
    """Forces [N] and moments [Nm] in the W-axis system, with the intermediates users ask for:
    slip stiffnesses Kx [N], Ky [N/rad], friction coefficients mux, muy, pneumatic trail t [m],
    residual moment Mzr [Nm], relaxation lengths sigma_kappa, sigma_alpha [m] (131)-(132),
    and the number of evaluations (Fz > 0) clipped to a validity range (per input and any).
    The intermediates are those of the Magic Formula evaluation itself (clipped inputs,
    load limited to [FZMIN, FZMAX], forward rolling): not scaled by the FZMIN rule or the
    VXLOW factor, not sign-reversed for Vx < 0; all zero for Fz <= 0."""
    Fx: object
    Fy: object
    Mx: object
    My: object
    Mz: object
    Kx: object
    Ky: object
    mux: object
    muy: object
    t: object
    Mzr: object
    sigma_kappa: object
    sigma_alpha: object
    n_clipped: int = 0
    clipped: dict | None = None

    def as_dict(self):
        return {f.name: getattr(self, f.name) for f in fields(self)}


def limits(tp: TireParams):
    """Validity ranges (KPUMIN..FZMAX) of a parameter set (see TireParams.limits)."""
    return tp.limits


def forward(P, Fz, kappa, alpha, gamma, Vx, phi, pressure, digit, ellipse, fittyp, xp):
    """Forces and moments of a forward-rolling tire (Vx >= 0, Fz > 0, inputs in range).

    digit: units digit of USE_MODE (1 pure Fx, 2 pure Fy, 3 uncombined, 4 combined,
    5 combined with turn slip). Returns (Fx, Fy, Mx, My, Mz, Kx, Ky, mux, muy, t, Mzr).
    """
    L = mf.load_terms(P, Fz, pressure)
    turn_slip = digit == 5
    Z = mf.turn_slip_zeta(P, L, kappa, alpha, phi, xp) if turn_slip else mf.NO_TURN_SLIP
    zero = 0.0 * Fz
    Lon = mf.pure_longitudinal(P, L, kappa, gamma, Z, xp)
    Lat = mf.pure_lateral(P, L, alpha, gamma, Z, turn_slip, phi, xp)
    combined = digit >= 4
    if combined and not ellipse:
        Gxa = mf.weight_x(P, L, kappa, alpha, xp)
        Gyk, SVyk = mf.weight_y(P, L, kappa, alpha, gamma, Lat.muy, xp)
        Fx = Lon.Fx0 * Gxa                                                   # (80)
        Fy = Lat.Fy0 * Gyk + SVyk                                            # (89)
    elif combined:
        Fx, Fy = mf.friction_ellipse(Lon.Fx0, Lat.Fy0, kappa, alpha, Lon, Lat, Fz, xp)
        SVyk = zero
        # (78) names the weighting function G_ykappa of (99) (1 when its coefficients are absent)
        Gyk = mf.weight_y(P, L, kappa, alpha, gamma, Lat.muy, xp)[0] if turn_slip else 1.0
    else:
        Fx, Fy, Gyk, SVyk = Lon.Fx0, Lat.Fy0, 1.0, zero
    if turn_slip:
        z7, z8 = mf.spin_moment_factors(P, L, phi, Lat.muy, Gyk, Z.eps_gamma, xp)
    else:
        z7, z8 = 1.0, 1.0
    A = mf.aligning_terms(P, L, alpha, gamma, Lat, Z, z7, z8, xp)
    a_t = alpha + A.SHt                                                      # (47)
    a_r = alpha + A.SHf                                                      # (49)
    if combined:
        kx_ky = Lon.Kx / mf.nonzero(Lat.Ky, xp)
        k2 = kx_ky * kx_ky * kappa * kappa
        tan_t, tan_r = xp.tan(a_t), xp.tan(a_r)
        a_t = xp.atan(xp.sqrt(tan_t * tan_t + k2)) * xp.sign(a_t)           # (106)
        a_r = xp.atan(xp.sqrt(tan_r * tan_r + k2)) * xp.sign(a_r)           # (107)
    t = mf.trail(A, a_t, xp)
    Mzr = mf.residual_moment(A, a_r, xp)
    if combined:
        s = ((P["SSZ1"] + P["SSZ2"] * Fy / L.Fz0p + (P["SSZ3"] + P["SSZ4"] * L.dfz) * gamma)
             * P["UNLOADED_RADIUS"] * P["LS"])                               # (108)
        Mz = -t * (Fy - SVyk) + Mzr + s * Fx                                 # (100), (103)
    else:
        Mz = -t * Lat.Fy0 + Mzr                                              # (45)
    My = mf.rolling_resistance(P, L, Fx, Vx, gamma, pressure, fittyp, Lon)
    if digit == 1:                                   # pure longitudinal: Fx, My
        Fy, Mz = zero, zero
    elif digit == 2:                                 # pure lateral: Fy, Mx, Mz
        Fx, My = zero, zero
    return Fx, Fy, None, My, Mz, Lon.Kx, Lat.Ky, Lon.mux, Lat.muy, t, Mzr


def low_speed_factor(Vx_abs, vxlow, xp):
    """Smooth reduction below VXLOW: 0.5 (1 - cos(pi |Vx| / VXLOW)), 1 above."""
    if vxlow <= 0.0:
        return 1.0
    r = xp.minimum(Vx_abs / vxlow, 1.0)
    return 0.5 * (1.0 - xp.cos(math.pi * r))


# Factors that carry the offsets (conicity, plysteer, camber and residual-moment shifts):
# in the transient models they fade out below VXLOW, where the tire stands on its deflection.
LOW_SPEED_SHIFT_FACTORS = ("LHX", "LVX", "LHY", "LVY", "LKG", "LRES", "LVYKA")


def evaluate(tp: TireParams, P, Fz, kappa, alpha, gamma, Vx, phi, pressure, digit: int, xp,
             transient: bool = False, scale_low_speed: bool = True):
    """Clip to the validity ranges, evaluate the forward model, apply the low-speed rules and
    reverse rolling. Works on numpy arrays (xp=NP) and floats (xp=SCALAR).

    P: the coefficient dict to use (tp.p, or a per-wheel copy with a road friction scale).
    transient: the inputs are practical slips of a transient model; below VXLOW the offsets
    and rolling resistance fade out. Otherwise, with scale_low_speed (a steady-state USE_MODE
    below 10), Fx, Fy, My, Mz are scaled down by the VXLOW factor.
    Returns (Fx, Fy, Mx, My, Mz, Kx, Ky, mux, muy, t, Mzr) in the W-axis system.
    """
    kmin, kmax, amin, amax, gmin, gmax, fzmin, fzmax = limits(tp)
    kappa, alpha, gamma = xp.clip(kappa, kmin, kmax), xp.clip(alpha, amin, amax), xp.clip(gamma, gmin, gmax)
    Fz_c = xp.clip(Fz, max(fzmin, 1e-9), fzmax)
    # below FZMIN: evaluated at FZMIN, scaled by Fz/FZMIN; Fz <= 0: nothing
    load_scale = xp.where(Fz <= 0.0, 0.0, xp.where(Fz < fzmin, Fz / max(fzmin, 1e-300), 1.0))
    Vx_abs = abs(Vx)
    direction = xp.where(Vx < 0.0, -1.0, 1.0)
    zero = 0.0 * Fz
    if digit == 0:
        return (zero,) * 11
    f_low = low_speed_factor(Vx_abs, P["VXLOW"], xp)
    if transient and (xp is not SCALAR or f_low < 1.0):
        P = dict(P)
        for key in LOW_SPEED_SHIFT_FACTORS:
            P[key] = P[key] * f_low
    Fx, Fy, Mx, My, Mz, Kx, Ky, mux, muy, t, Mzr = forward(
        P, Fz_c, kappa, alpha, gamma, Vx_abs, phi, pressure, digit, tp.friction_ellipse, tp.fittyp, xp)
    if transient:
        My = My * f_low
    elif scale_low_speed:
        Fx, Fy, My, Mz = Fx * f_low, Fy * f_low, My * f_low, Mz * f_low
    Mx = zero if digit == 1 else mf.overturning_moment(P, mf.load_terms(P, Fz_c, pressure), Fy, gamma, xp)
    s = load_scale
    # intermediates are those of the Magic Formula evaluation itself (clipped inputs, limited
    # load, forward rolling): not scaled, not reversed; 0 for a tire off the ground
    on = xp.where(Fz > 0.0, 1.0, 0.0)
    return (direction * Fx * s, Fy * s, Mx * s, direction * My * s, direction * Mz * s,
            Kx * on, Ky * on, mux * on + zero, muy * on + zero, t * on + zero, Mzr * on)


def steady_state(tp: TireParams, Fz, kappa, alpha, gamma=0.0, Vx=None, phi=0.0,
                 pressure=None, use_mode: int | None = None) -> SteadyState:
    """Steady-state PAC2002 forces and moments for broadcastable numpy inputs.

    Fz [N], kappa [-], alpha [rad], gamma [rad], Vx [m/s] (None: LONGVL), phi [1/m] turn
    slip/spin (used when the units digit of USE_MODE is 5), pressure [Pa] (None: IP or IP_NOM).
    use_mode overrides the file's USE_MODE (sign ignored here: mirroring is fixed at load).
    Non-finite inputs raise ValueError.
    """
    P = tp.p
    if Vx is None:
        Vx = P["LONGVL"]
    if pressure is None:
        pressure = default_pressure(P)
    mode = abs(tp.use_mode if use_mode is None else int(use_mode))
    digit = mode % 10
    inputs = (Fz, kappa, alpha, gamma, Vx, phi, pressure)
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in inputs))
    shape = arrays[0].shape
    size = arrays[0].size
    if size <= SCALAR_MAX_POINTS:
        # a few points: Python floats, several times faster than numpy's call overhead
        cols_in = [a.ravel().tolist() for a in arrays]
        for name, col in zip(INPUT_NAMES, cols_in):
            if not all(map(math.isfinite, col)):
                raise ValueError(f"steady_state: {name} contains NaN or inf")
        if P.get("IP_NOM", 0.0) > 0.0 and min(cols_in[6]) <= 0.0:
            raise ValueError("steady_state: pressure must be > 0")
        points = list(zip(*cols_in))
        counts = clip_counts_points(tp, points)
        rows = [_point(tp, P, *pt, digit, mode) for pt in points]
        cols = [np.array([r[k] for r in rows], float).reshape(shape) for k in range(13)]
        return SteadyState(*cols, n_clipped=counts.pop("any"), clipped=counts)
    for name, a in zip(INPUT_NAMES, arrays):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"steady_state: {name} contains NaN or inf")
    Fz, kappa, alpha, gamma, Vx, phi, pressure = arrays
    if P.get("IP_NOM", 0.0) > 0.0 and np.any(pressure <= 0.0):
        raise ValueError("steady_state: pressure must be > 0")
    counts = clip_counts(tp, Fz, kappa, alpha, gamma)
    # blocks that stay in the CPU cache: about 2x faster than whole-array passes at 1e6
    flat = [np.ascontiguousarray(a).reshape(-1) for a in arrays]
    cols = [np.empty(size) for _ in range(13)]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for lo in range(0, size, BLOCK):
            fz, k, a, g, vx, ph, p = (x[lo:lo + BLOCK] for x in flat)
            out = (*evaluate(tp, P, fz, k, a, g, vx, ph, p, digit, NP, scale_low_speed=mode < 10),
                   *relaxation(tp, P, fz, g, p, NP))
            for col, o in zip(cols, out):
                col[lo:lo + BLOCK] = o
    return SteadyState(*(c.reshape(shape) for c in cols), n_clipped=counts.pop("any"), clipped=counts)

BLOCK = 8192


SCALAR_MAX_POINTS = 16
INPUT_NAMES = ("Fz", "kappa", "alpha", "gamma", "Vx", "phi", "pressure")


def relaxation(tp, P, Fz, gamma, pressure, xp):
    *_, gmin, gmax, fzmin, fzmax = limits(tp)
    Fz_c = xp.clip(Fz, max(fzmin, 1e-9), fzmax)
    return mf.relaxation_lengths(P, mf.load_terms(P, Fz_c, pressure), xp.clip(gamma, gmin, gmax), xp)


def _point(tp, P, Fz, kappa, alpha, gamma, Vx, phi, pressure, digit, mode):
    return (*evaluate(tp, P, Fz, kappa, alpha, gamma, Vx, phi, pressure, digit, SCALAR,
                      scale_low_speed=mode < 10),
            *relaxation(tp, P, Fz, gamma, pressure, SCALAR))


def default_pressure(P) -> float:
    return P.get("IP", P.get("IP_NOM", 0.0))


def clip_counts_points(tp: TireParams, points) -> dict:
    """clip_counts for a few points given as (Fz, kappa, alpha, gamma, ...) tuples."""
    kmin, kmax, amin, amax, gmin, gmax, fzmin, fzmax = limits(tp)
    n = {"kappa": 0, "alpha": 0, "gamma": 0, "Fz": 0, "any": 0}
    for Fz, k, a, g, *_ in points:
        if Fz <= 0.0:
            continue
        hit = (not kmin <= k <= kmax, not amin <= a <= amax, not gmin <= g <= gmax,
               not fzmin <= Fz <= fzmax)
        for key, h in zip(("kappa", "alpha", "gamma", "Fz"), hit):
            n[key] += h
        n["any"] += any(hit)
    return n


def clip_counts(tp: TireParams, Fz, kappa, alpha, gamma) -> dict:
    """How many evaluations (Fz > 0) each validity range clips, and how many any range."""
    kmin, kmax, amin, amax, gmin, gmax, fzmin, fzmax = limits(tp)
    loaded = Fz > 0.0
    ck = loaded & ((kappa < kmin) | (kappa > kmax))
    ca = loaded & ((alpha < amin) | (alpha > amax))
    cg = loaded & ((gamma < gmin) | (gamma > gmax))
    cf = loaded & ((Fz > fzmax) | (Fz < fzmin))
    return {"kappa": int(ck.sum()), "alpha": int(ca.sum()), "gamma": int(cg.sum()),
            "Fz": int(cf.sum()), "any": int((ck | ca | cg | cf).sum())}
