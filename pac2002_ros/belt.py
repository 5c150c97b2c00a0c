"""Belt dynamics (BELT_DYNAMICS = 'YES'): the belt as a rigid ring on a six-degree-of-freedom
bushing to the rim, equations (171)-(199).

The belt moves relative to the rim by q = (x_b, y_b, z_b, gamma_b, theta_b, psi_b)
(translations along W x, y, z; rotations about x, the axle, z). Each degree of freedom obeys

    m q'' + k q' + c q = F            (171)-(176), m = mb or Ibx, Iby, Ibz (185)-(187)

with the bushing stiffness c (181)-(182), its speed dependence (177)-(180) and damping k
(183)-(184). F is what the road puts on the belt: the contact-mass model between belt and road
(189)-(199) (`contact_mass.ContactMassState` with the belt-contact parameters), the vertical
residual spring and the torques of those forces about the belt centre (the contact point lies
Re below it). The rim receives the bushing wrench c q + k q'.

Local solver: sub-steps of at most H_BELT, the rim's inputs interpolated linearly from the
previous step's to the new ones (first-order hold); in each the contact mass advances (its own
linearly implicit step) with the belt's slip velocities, then every belt degree of freedom
advances by the exact solution of its damped oscillator with the force held over the
sub-step — exact natural frequencies and damping, stable for any sub-step. The gyroscopic
coupling of the spinning ring (Iby Omega) between gamma_b and psi_b enters as a torque from
the previous sub-step. Rim accelerations and the belt's weight are not modelled (the rim's
motion is prescribed by the simulator). Small-camber approximation: the bushing axes are
taken as the W-axis directions.
"""
from __future__ import annotations

import math

from .contact_mass import ContactMassState

H_BELT = 1e-3            # [s] largest sub-step of the belt solver
XB, YB, ZB, GB, TB, PB = range(6)


def belt_parameters(P) -> dict:
    """(181)-(187) and (192)-(199) from [BELT_PARAMETERS] (QKCFI absent: QKCY)."""
    m0, Fz0, R0 = P["TYRE_MASS"], P["FNOMIN"], P["UNLOADED_RADIUS"]
    if not m0 > 0.0:
        raise ValueError("belt dynamics need TYRE_MASS > 0 in [BELT_PARAMETERS]")
    lin, rot = Fz0 / R0, Fz0 * R0
    kl, kr = 2.0 * math.sqrt(m0 * Fz0 / R0), 2.0 * math.sqrt(m0 * Fz0 * R0 ** 3)
    g = P.get
    mass = (g("QMB", 0.0) * m0,) * 3
    inertia = (g("QIBXZ", 0.0) * m0 * R0 * R0, g("QIBY", 0.0) * m0 * R0 * R0,
               g("QIBXZ", 0.0) * m0 * R0 * R0)
    c = (g("QCBXZ", 0.0) * lin, g("QCBY", 0.0) * lin, g("QCBXZ", 0.0) * lin,      # (181)
         g("QCBGM", 0.0) * rot, g("QCBTH", 0.0) * rot, g("QCBGM", 0.0) * rot)      # (182)
    k = (g("QKBXZ", 0.0) * kl, g("QKBY", 0.0) * kl, g("QKBXZ", 0.0) * kl,         # (183)
         g("QKBGM", 0.0) * kr, g("QKBTH", 0.0) * kr, g("QKBGM", 0.0) * kr)         # (184)
    if min(mass + inertia + c) <= 0.0:
        raise ValueError("belt dynamics need QMB, QIBXZ, QIBY, QCBXZ, QCBY, QCBGM, QCBTH > 0")
    qkcfi = g("QKCFI", g("QKCY", 0.0))
    contact = {"MC": g("QMC", 0.0) * m0, "IC": g("QIC", 0.0) * m0 * R0 * R0,        # (198), (199)
               "CX": g("QCCX", 0.0) * lin, "CY": g("QCCY", 0.0) * lin,             # (192), (193)
               "CP": g("QCCFI", 0.0) * rot,                                        # (194)
               "KX": 2.0 * g("QKCX", 0.0) * math.sqrt(m0 * Fz0 / R0),              # (195)
               "KY": 2.0 * g("QKCY", 0.0) * math.sqrt(m0 * Fz0 / R0),              # (196)
               "KP": 2.0 * qkcfi * math.sqrt(m0 * Fz0 * R0 ** 3)}                  # (197)
    return {"m": mass + inertia, "c0": c, "k": k, "qbv": (g("QBVXZ", 0.0), g("QBVTH", 0.0)),
            "contact": contact}


def oscillator(q, w, m, k, c, F, h):
    """Exact (q, w) after h of m q'' + k q' + c q = F with F constant (c > 0, k >= 0)."""
    qs = F / c
    y0, v0 = q - qs, w
    a = 0.5 * k / m                     # decay rate
    wn2 = c / m
    d2 = wn2 - a * a
    e = math.exp(-a * h)
    if d2 > 1e-12 * wn2:                # under-damped
        wd = math.sqrt(d2)
        cs, sn = math.cos(wd * h), math.sin(wd * h)
        B = (v0 + a * y0) / wd
        y = e * (y0 * cs + B * sn)
        return qs + y, -a * y + e * wd * (B * cs - y0 * sn)
    if d2 < -1e-12 * wn2:               # over-damped: two real roots
        s = math.sqrt(-d2)
        r1, r2 = -a + s, -a - s
        A2 = (v0 - r1 * y0) / (r2 - r1)
        A1 = y0 - A2
        e1, e2 = math.exp(r1 * h), math.exp(r2 * h)
        return qs + A1 * e1 + A2 * e2, A1 * r1 * e1 + A2 * r2 * e2
    y = e * (y0 + (v0 + a * y0) * h)    # critically damped
    return qs + y, e * (v0 + (v0 + a * y0) * h) - a * y


class BeltState:
    """Belt of one wheel (12 states) and the contact mass between belt and road."""

    def __init__(self, turn_slip: bool):
        self.q = [0.0] * 6
        self.w = [0.0] * 6
        self.contact = ContactMassState(turn_slip, h_max=H_BELT)
        self.rim = (0.0,) * 6              # bushing wrench on the rim: Fx, Fy, Fz, Tx, Ty, Tz
        self._prev_in = None               # rim inputs of the previous step (first-order hold)

    def relax_to_zero(self):
        self.q, self.w = [0.0] * 6, [0.0] * 6
        self.contact.relax_to_zero()
        self.rim = (0.0,) * 6
        self._prev_in = None

    def stiffness(self, B, Omega):
        """(177)-(180): radial and torsional stiffness fall with speed and belt deflection."""
        c = list(B["c0"])
        qv = abs(Omega) / self._V0 * math.sqrt(self.q[XB] ** 2 + self.q[ZB] ** 2)       # (177)
        r = math.sqrt(qv)
        qbvxz, qbvth = B["qbv"]
        c[XB] *= 1.0 - qbvxz * r                                                         # (178)
        c[ZB] *= 1.0 - qbvxz * r                                                         # (179)
        c[TB] *= 1.0 - qbvth * r                                                         # (180)
        return c

    def advance(self, B, P, road, inputs, rho, Fz_of, Re, Omega, dt, setup_contact):
        """One step: returns the bushing wrench on the rim (Fx, Fy, Fz, Tx, Ty, Tz), W axes.

        inputs = (Vx, Vsx, Vsy, psi_dot, spin_g) of the rim; Fz_of(rho) the vertical load (8)
        for a deflection; setup_contact(inputs_belt, rho_belt) prepares the contact mass."""
        self._V0 = P["LONGVL"]
        n_sub = max(1, math.ceil(dt / H_BELT - 1e-9)) if dt > 0.0 else 0
        h = dt / n_sub if n_sub else 0.0
        m, k = B["m"], B["k"]
        Iby = m[TB]
        # the vertical residual spring: in series with the bushing, the total static load
        # equals (8): F_res = F8(rho) + c_res (z* - z_b), z* = F8(rho)/c_bz (decisions.md)
        F8 = Fz_of(rho) if rho > 0.0 else 0.0
        k8 = (Fz_of(rho + 1e-6) - F8) / 1e-6 if F8 > 0.0 else 0.0
        old = inputs if (self._prev_in is None or n_sub == 0) else self._prev_in
        for step in range(max(n_sub, 1)):
            c = self.stiffness(B, Omega)
            q, w = self.q, self.w
            frac = (step + 1) / n_sub if n_sub else 1.0
            Vx, Vsx, Vsy, psi_dot, spin_g = (a + frac * (b - a) for a, b in zip(old, inputs))
            c_res = k8 * c[ZB] / (c[ZB] - k8) if c[ZB] > 1.01 * k8 else 100.0 * k8
            Fres = max(F8 + c_res * (F8 / c[ZB] - q[ZB]), 0.0) if F8 > 0.0 else 0.0
            if Fres > 0.0:
                belt_in = (Vx, Vsx + w[XB] - w[TB] * Re, Vsy + w[YB] + Re * w[GB],
                           psi_dot + w[PB], spin_g)
                setup_contact(belt_in, rho - q[ZB], Fres)
                if n_sub == 0:
                    self.contact.steady()
                else:
                    self.contact.advance(h)
                Fcx, Fcy, Mcz = self.contact.outputs
                Mcx, Mcy = self.contact.moments
            else:                              # off the ground: the belt vibrates freely
                self.contact.relax_to_zero()
                Fcx = Fcy = Mcz = Mcx = Mcy = 0.0
            # forces on the belt: contact (at Re below the centre), residual, gyroscopic
            F = [Fcx, Fcy, Fres, Re * Fcy + Mcx + Iby * Omega * w[PB],
                 -Re * Fcx + Mcy, Mcz - Iby * Omega * w[GB]]
            if n_sub == 0:                     # equilibrium
                self.q = [f / ci for f, ci in zip(F, c)]
                self.w = [0.0] * 6
                break
            new = [oscillator(q[j], w[j], m[j], k[j], c[j], F[j], h) for j in range(6)]
            self.q = [a for a, _ in new]
            self.w = [b for _, b in new]
        self._prev_in = inputs
        c = self.stiffness(B, Omega)
        self.rim = tuple(ci * qi + ki * wi for ci, qi, ki, wi in zip(c, self.q, k, self.w))
        return self.rim
