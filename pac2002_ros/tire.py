"""A PAC2002 tire set for N wheels in the time domain: kinematics, vertical load, transient
states (the local solver) and the wrench at the wheel centre.

    tire = Tire(path, sides=["left", "right", "left", "right"])
    out = tire.step(WheelInput(...), dt)       # dt from the caller's stamps, never a clock

Wheels are evaluated one by one with Python floats (xp.SCALAR): for a handful of wheels that
is several times faster than numpy's per-call overhead. Kinematics and the wrench transform
are vectorised over the wheels.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import kinematics as kin
from . import magic_formula as mf
from .params import SCALING_FACTORS, TireParams, load_tire
from .steady_state import clip_counts_points, default_pressure, evaluate, relaxation
from .belt import BeltState, belt_parameters
from .contact_mass import ContactMassState, contact_parameters
from .transient import LinearState
from .vertical import Vertical
from .xp import SCALAR

V_MIN = 0.1          # [m/s] slip denominators never smaller than this
PHI_SAT_ARG = 2.0    # B_Drphi R0 phi at which the contact patch's stored turn slip saturates


def _rows(a, n: int, k: int) -> list:
    """An (n, k) input (or one k-vector for all wheels) as nested Python lists."""
    a = np.asarray(a, float)
    if a.shape != (n, k):
        a = np.broadcast_to(a.reshape(-1, k), (n, k))
    return a.tolist()


@dataclass
class WheelInput:
    """State of N wheel bodies and the road under each, in one world frame (SI).

    orientation: ROS quaternion (x, y, z, w) of the wheel body (its y axis is the spin axis).
    velocity / angular_velocity: absolute, in the world frame. road_point, road_normal: the
    local road plane. mu: road friction scale (multiplies LMUX and LMUY). valid: rows the
    caller already knows to be unusable (they produce zero output)."""
    position: np.ndarray
    orientation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    road_point: np.ndarray
    road_normal: np.ndarray
    mu: np.ndarray | None = None
    valid: np.ndarray | None = None


@dataclass
class TireOutput:
    """force, torque: (N,3) world frame, road on wheel, torque about the wheel centre.
    Fx..Mz: (N,) TYDEX W-axis at the contact point. Slip quantities: kappa, alpha, gamma,
    phi, Vx, Re, rho and the practical slips kappa_t, alpha_t the forces were computed with."""
    force: np.ndarray
    torque: np.ndarray
    Fx: np.ndarray
    Fy: np.ndarray
    Fz: np.ndarray
    Mx: np.ndarray
    My: np.ndarray
    Mz: np.ndarray
    kappa: np.ndarray
    alpha: np.ndarray
    gamma: np.ndarray
    phi: np.ndarray
    Vx: np.ndarray
    Re: np.ndarray
    rho: np.ndarray
    kappa_t: np.ndarray
    alpha_t: np.ndarray
    in_contact: np.ndarray
    ok: np.ndarray
    clipped: np.ndarray
    contact_point: np.ndarray
    belt: np.ndarray | None = None    # (N, 12) belt q (x, y, z, gamma, theta, psi) and q' vs the rim


ROW_FIELDS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz", "kappa", "alpha", "gamma", "phi", "Vx",
              "Re", "rho", "kappa_t", "alpha_t")


@dataclass
class WheelForces:
    """One wheel's result of `Tire.contact_step` (W-axis, floats)."""
    Fx: float = 0.0
    Fy: float = 0.0
    Fz: float = 0.0
    Mx: float = 0.0
    My: float = 0.0
    Mz: float = 0.0
    kappa: float = 0.0
    alpha: float = 0.0
    gamma: float = 0.0
    phi: float = 0.0
    Vx: float = 0.0
    Re: float = 0.0
    rho: float = 0.0
    kappa_t: float = 0.0
    alpha_t: float = 0.0
    clipped: int = 0
    belt: tuple = ()


@dataclass
class Stats:
    steps: int = 0
    resets: int = 0            # states re-initialised (first step, dt <= 0, dt > max_dt, reset())
    invalid: int = 0           # wheel evaluations with unusable input (zero output)
    airborne: int = 0          # wheel evaluations without road contact
    clipped: int = 0           # wheel evaluations with an input clipped to a validity range
    warnings: list = field(default_factory=list)


class Tire:
    """N wheels sharing one property file; each wheel has its mounting side and its states."""

    def __init__(self, source, sides=("left",), use_mode: int | None = None,
                 max_dt: float = 0.1, pressure: float | None = None, h_max: float = 2.5e-3):
        self.sides = [s.lower() for s in sides]
        self.n = len(self.sides)
        self._params = {}
        for side in sorted(set(self.sides)):
            tp = source if isinstance(source, TireParams) and source.side == side else None
            if tp is None:
                path = source.path if isinstance(source, TireParams) else source
                tp = load_tire(path, side=side, use_mode=use_mode)
            self._params[side] = tp
        tp0 = self._params[self.sides[0]]
        self.use_mode = tp0.use_mode
        self.digit = self.use_mode % 10
        self.transient = self.use_mode >= 10           # 11-15 linear, 21-25 contact mass
        self.contact_mass = self.use_mode >= 20
        self.belt = tp0.belt_dynamics                 # USE_MODE is then 24 or 25 (params)
        self.max_dt = float(max_dt)
        self.vertical = {side: Vertical(tp) for side, tp in self._params.items()}
        self._scaling = dict(tp0.scaling)
        self._pending: dict[str, float] = {}
        self.pressure = default_pressure(tp0.p) if pressure is None else float(pressure)
        self._mu = np.ones(self.n)
        self._wheel_P = [None] * self.n
        self._wheel_C = [None] * self.n
        self._wheel_B = [None] * self.n
        self._K = [(1.0, 1.0)] * self.n             # |Kx|, |Ky| of the last evaluation
        if self.belt:
            self._states = [BeltState(self.digit == 5) for _ in range(self.n)]
        elif self.contact_mass:
            self._states = [ContactMassState(self.digit == 5, h_max) for _ in range(self.n)]
        else:
            self._states = [LinearState() for _ in range(self.n)]
        self._prev_F = [(0.0, 0.0)] * self.n
        self._maxwell = [(0.0, 0.0)] * self.n       # (force, rho_dot) of the Maxwell element

        self._initialised = False
        self.stats = Stats()
        self._rebuild_wheel_params()

    # -- parameters -------------------------------------------------------------------
    @property
    def scaling(self) -> dict[str, float]:
        return dict(self._scaling, **self._pending)

    def params(self, wheel: int = 0) -> TireParams:
        return self._params[self.sides[wheel]]

    def set_scaling(self, **factors: float):
        """Queue scaling-factor changes; they take effect together at the next step."""
        for k, v in factors.items():
            if k not in SCALING_FACTORS:
                raise KeyError(f"not a scaling factor: {k}")
            v = float(v)
            if not math.isfinite(v):
                raise ValueError(f"scaling factor {k} must be finite")
            self._pending[k] = v

    def set_pressure(self, pressure: float):
        pressure = float(pressure)
        if not (math.isfinite(pressure) and pressure > 0.0):
            raise ValueError("inflation pressure must be a finite value > 0 Pa")
        self.pressure = pressure

    def reset(self):
        """Forget the transient states: the next step re-initialises them at steady state."""
        self._initialised = False

    def _apply_pending(self, mu):
        changed = bool(self._pending)
        if changed:
            self._scaling.update(self._pending)
            self._pending.clear()
        if mu is not None:
            mu = np.asarray(mu, float).reshape(-1)
            mu = np.where(np.isfinite(mu) & (mu >= 0.0), mu, 1.0)
            if not np.array_equal(mu, self._mu):
                self._mu = np.broadcast_to(mu, (self.n,)).copy()
                changed = True
        if changed:
            self._rebuild_wheel_params()

    def _rebuild_wheel_params(self):
        for i, side in enumerate(self.sides):
            P = dict(self._params[side].p)
            P.update(self._scaling)
            P["LMUX"] *= float(self._mu[i])
            P["LMUY"] *= float(self._mu[i])
            self._wheel_P[i] = P
            self._wheel_C[i] = C = contact_parameters(P) if self.transient else None
            if self.belt:
                self._wheel_B[i] = belt_parameters(P)
            if C is not None and not self._initialised:
                self._K[i] = (C["Kx0"], C["Ky0"])       # until the first evaluation

    # -- stepping ---------------------------------------------------------------------
    def step(self, inp: WheelInput, dt: float) -> TireOutput:
        """Advance all wheels by dt [s] (from message stamps) and return their forces."""
        self._apply_pending(inp.mu)
        n = self.n
        rows3 = [_rows(a, n, 3) for a in (inp.position, inp.velocity, inp.angular_velocity,
                                          inp.road_point, inp.road_normal)]
        quats = _rows(inp.orientation, n, 4)
        given = [True] * n if inp.valid is None else np.broadcast_to(inp.valid, (n,)).tolist()
        dt = self._check_dt(dt)
        rows, forces, torques, points, ok = [], [], [], [], []
        for i in range(n):
            pos, vel, omega, p_road, normal = (r[i] for r in rows3)
            c = kin.wheel_contact(pos, quats[i], vel, omega, p_road, normal) if given[i] else None
            if c is None:
                self.stats.invalid += 1
                rows.append(WheelForces())
                forces.append((0.0, 0.0, 0.0))
                torques.append((0.0, 0.0, 0.0))
                points.append((0.0, 0.0, 0.0))
                ok.append(False)
                continue
            ex, ey, ez, C, Rl, gamma, Vx, Vy, rho_dot, Omega, psi_dot = c
            r = self.contact_step(i, Rl, rho_dot, Omega, Vx, Vy, psi_dot, gamma, dt)
            F, M = kin.wheel_wrench(c, pos, r.Fx, r.Fy, r.Fz, r.Mx, r.My, r.Mz)
            rows.append(r)
            forces.append(F)
            torques.append(M)
            points.append(C)
            ok.append(True)
        self._initialised = True
        self.stats.steps += 1
        table = np.array([[getattr(r, f) for f in ROW_FIELDS] for r in rows]).T
        cols = dict(zip(ROW_FIELDS, table))
        return TireOutput(force=np.array(forces), torque=np.array(torques),
                          in_contact=cols["Fz"] > 0.0, ok=np.array(ok),
                          clipped=np.array([r.clipped for r in rows]),
                          contact_point=np.array(points),
                          belt=np.array([r.belt or (0.0,) * 12 for r in rows]) if self.belt else None,
                          **cols)

    def _check_dt(self, dt) -> float:
        dt = float(dt)
        if not self._initialised:
            self.stats.resets += 1
            return 0.0
        if not (math.isfinite(dt) and 0.0 < dt <= self.max_dt):
            self.stats.resets += 1
            self.stats.warnings.append(f"dt = {dt!r} s outside (0, {self.max_dt}]: states re-initialised")
            del self.stats.warnings[:-20]
            self._initialised = False
            return 0.0
        return dt

    def contact_step(self, i: int, Rl, rho_dot, Omega, Vx, Vy, psi_dot, gamma, dt,
                     Fz_given: float | None = None) -> WheelForces:
        """One wheel: vertical load (or the prescribed Fz_given), slips, states, forces.
        dt = 0 initialises the states at the steady state of this input."""
        side = self.sides[i]
        tp, vert, P = self._params[side], self.vertical[side], self._wheel_P[i]
        state = self._states[i]
        rho = vert.deflection(Rl, Omega)
        if self.belt:
            return self._belt_step(i, tp, vert, P, Rl, rho, rho_dot, Omega, Vx, Vy, psi_dot,
                                   gamma, dt, Fz_given)
        if Fz_given is None:
            if rho <= 0.0:
                self.stats.airborne += 1
                state.relax_to_zero()
                self._prev_F[i] = (0.0, 0.0)
                self._maxwell[i] = (0.0, 0.0)
                return WheelForces(gamma=gamma, Vx=Vx, rho=rho, Re=vert.free_radius(Omega))
            Fx_prev, Fy_prev = self._prev_F[i]
            Fz = vert.tire_load(rho, rho_dot, Omega, Fx_prev, Fy_prev, gamma, self._dpi(P))
            if vert.maxwell is not None:
                if dt > 0.0:
                    Fm, rd_prev = self._maxwell[i]
                    Fm = vert.maxwell_force(Fm, rd_prev, rho_dot, dt)
                else:                                   # steady state: the damper carries it
                    Fm = vert.maxwell[1] * rho_dot
                self._maxwell[i] = (Fm, rho_dot)
                Fz = max(Fz + Fm, 0.0)
            Fz_rim, Mx_rim = vert.bottoming(rho, gamma)
        else:
            Fz, Fz_rim, Mx_rim = Fz_given, 0.0, 0.0
        Re = vert.effective_rolling_radius(rho, Omega)
        Vsx, Vsy, kappa, alpha, eps_gamma, spin_g, phi = self._slips(P, Fz, Vx, Vy, Omega, Re,
                                                                     psi_dot, gamma)
        kappa_t, alpha_t, dv_dt = kappa, alpha, 0.0
        if self.contact_mass and Fz > 0.0:
            Fx, Fy, Mx, My, Mz, kappa_t, alpha_t, dv_dt = self._contact_mass_step(
                i, tp, P, Fz, rho, gamma, Vx, Vsx, Vsy, psi_dot, spin_g, eps_gamma, dt)
        elif self.transient and Fz > 0.0:
            sk, sa = relaxation(tp, P, Fz, gamma, self.pressure, SCALAR)
            C, (Kx, Ky) = self._wheel_C[i], self._K[i]
            low = (P["VXLOW"], C["KX"] / max(Kx, 1.0), C["KY"] / max(Ky, 1.0))
            if dt <= 0.0:
                state.steady(Vx, Vsx, Vsy, sk, sa, V_MIN)
                kappa_t, alpha_t = state.slips(Vx, sk, sa, Vsx, Vsy, low)
            else:
                (kappa_t, alpha_t), dv_dt = state.advance(Vx, Vsx, Vsy, sk, sa, dt, low)
        if not (self.contact_mass and Fz > 0.0):
            Fx, Fy, Mx, My, Mz, Kx, Ky, *_ = evaluate(
                tp, P, Fz, kappa_t, alpha_t, gamma, Vx, phi, self.pressure, self.digit, SCALAR,
                transient=self.transient)
            if Fz > 0.0:
                self._K[i] = (abs(Kx), abs(Ky))
        if self.transient:
            # (200)-(203): gyroscopic couple, with cos[arctan(Br alpha_r,eq)] = 1 (202)
            Mz += P["QTZ1"] * P["LGYR"] * P["MBELT"] * Omega * Re * dv_dt
        clipped = self._clipped(tp, Fz, kappa_t, alpha_t, gamma)
        self._prev_F[i] = (Fx, Fy)
        return WheelForces(Fx, Fy, Fz + Fz_rim, Mx + Mx_rim, My, Mz, kappa, alpha, gamma, phi,
                           Vx, Re, rho, kappa_t, alpha_t, clipped)

    def _belt_step(self, i, tp, vert, P, Rl, rho, rho_dot, Omega, Vx, Vy, psi_dot, gamma, dt,
                   Fz_given):
        """Belt dynamics: the rim receives the bushing wrench; reported as the equivalent
        forces and moments at the contact point C (W axes), so that the wrench at the wheel
        centre is the bushing's."""
        state, B = self._states[i], self._wheel_B[i]
        Fx_prev, Fy_prev = self._prev_F[i]
        dpi = self._dpi(P)
        if Fz_given is None:
            def Fz_of(r):
                return vert.tire_load(r, rho_dot, Omega, Fx_prev, Fy_prev, gamma, dpi)
            if rho <= 0.0:
                self.stats.airborne += 1
        else:
            def Fz_of(r):
                return Fz_given
            rho = max(rho, 1e-6)
        Re = vert.effective_rolling_radius(max(rho, 0.0), Omega)
        Fz0p = P["FNOMIN"] * P["LFZO"]
        Fz8 = Fz_of(rho) if rho > 0.0 else 0.0
        Vsx, Vsy, kappa, alpha, eps_gamma, spin_g, phi = self._slips(P, Fz8, Vx, Vy, Omega, Re,
                                                                     psi_dot, gamma)
        contact = state.contact
        phi_sat = self._phi_sat(P, max(Fz8, 1.0), contact.muy, eps_gamma)

        def setup_contact(inputs_b, rho_b, Fres):
            contact.setup(P, B["contact"], max(rho_b, 0.0), (Fres - Fz0p) / Fz0p,
                          self._road_model(tp, P, Fres, gamma, Vx), inputs_b, phi_sat)

        Fx, Fy, Fz, Tx, Ty, Tz = state.advance(B, P, None, (Vx, Vsx, Vsy, psi_dot, spin_g),
                                               rho, Fz_of, Re, Omega, dt, setup_contact)
        if Fz8 > 0.0:
            contact.muy = getattr(self, "_last_muy", contact.muy)
        # equivalent wrench at C: M_C = T - r x F, r = C - centre = Rl (0, sin g, -cos g)
        ry, rz = Rl * math.sin(gamma), -Rl * math.cos(gamma)
        Mx, My, Mz = Tx - (ry * Fz - rz * Fy), Ty - rz * Fx, Tz + ry * Fx
        kappa_t, alpha_t, *_ = contact.slips(Vx)
        self._prev_F[i] = (Fx, Fy)
        clipped = self._clipped(tp, Fz, kappa_t, alpha_t, gamma)
        return WheelForces(Fx, Fy, Fz, Mx, My, Mz, kappa, alpha, gamma, phi, Vx, Re, rho,
                           kappa_t, alpha_t, clipped, tuple(state.q) + tuple(state.w))

    def _road_model(self, tp, P, Fz, gamma, Vx):
        """The Magic Formula as the contact body sees it: (kappa, alpha, phi_F, phi_M) ->
        (Fx, Fy, Mz, Mx, My), physical (W-axis) for this step's load and speed."""
        digit, pressure = self.digit, self.pressure

        def road(kappa, alpha, phi_F, phi_M):
            out = evaluate(tp, P, Fz, kappa, alpha, gamma, Vx, phi_F, pressure, digit, SCALAR,
                           transient=True)
            Mz = out[4]
            if digit == 5 and phi_M != phi_F:      # (156): moments with phi'_M
                Mz = evaluate(tp, P, Fz, kappa, alpha, gamma, Vx, phi_M, pressure, digit,
                              SCALAR, transient=True)[4]
            self._last_muy = out[8]
            return out[0], out[1], Mz, out[2], out[3]
        return road

    def _phi_sat(self, P, Fz, muy, eps_gamma):
        """Turn slip where the spin torque (71) reaches sin(arctan 2) = 89 % of its peak."""
        if self.digit != 5:
            return math.inf
        L = mf.load_terms(P, Fz, self.pressure)
        *_, BDrp = mf.spin_moment_shape(P, L, muy, eps_gamma, SCALAR)
        return PHI_SAT_ARG / max(abs(BDrp) * P["UNLOADED_RADIUS"], 1e-9)

    def _contact_mass_step(self, i, tp, P, Fz, rho, gamma, Vx, Vsx, Vsy, psi_dot, spin_g,
                           eps_gamma, dt):
        """Advance the contact-mass states of wheel i; forces on the rim and slips."""
        state = self._states[i]
        Fz0p = P["FNOMIN"] * P["LFZO"]
        state.setup(P, self._wheel_C[i], rho, (Fz - Fz0p) / Fz0p, self._road_model(tp, P, Fz, gamma, Vx),
                    (Vx, Vsx, Vsy, psi_dot, spin_g), self._phi_sat(P, Fz, state.muy, eps_gamma))
        if dt <= 0.0:
            state.steady()
        else:
            state.advance(dt)
        state.muy = self._last_muy
        Fx, Fy, Mz = state.outputs
        kappa_t, alpha_t, *_ = state.slips(Vx)
        Mx, My = state.moments
        dv_dt = state.x[4] - Vsy                                              # (144)
        return Fx, Fy, Mx, My, Mz, kappa_t, alpha_t, dv_dt

    @staticmethod
    def _slips(P, Fz, Vx, Vy, Omega, Re, psi_dot, gamma):
        """(1)-(7) for one wheel: Vsx, Vsy, kappa, alpha, eps_gamma (68), the camber part of
        the spin (1 - eps_gamma) Omega sin(gamma) (154) and phi (ISO form, decisions.md);
        denominators never below V_MIN."""
        Vsx = Vx - Omega * Re                                              # (1), (2)
        speed = max(abs(Vx), V_MIN)
        Vx_g = -speed if Vx < 0.0 else speed
        Fz0p = P["FNOMIN"] * P["LFZO"]
        eps_gamma = mf.camber_reduction(P, (Fz - Fz0p) / Fz0p)
        spin_g = (1.0 - eps_gamma) * Omega * math.sin(gamma)
        return (Vsx, Vy, -Vsx / Vx_g, math.atan(Vy / speed), eps_gamma, spin_g,   # (3), (4)
                (psi_dot + spin_g) / Vx_g)                                        # (6)/(7)

    def _dpi(self, P) -> float:
        p0 = P.get("IP_NOM", 0.0) * P["LIP"]
        return (self.pressure - p0) / p0 if p0 > 0.0 else 0.0

    def _clipped(self, tp, Fz, kappa, alpha, gamma) -> int:
        c = clip_counts_points(tp, ((Fz, kappa, alpha, gamma),))["any"]
        self.stats.clipped += c
        return c
