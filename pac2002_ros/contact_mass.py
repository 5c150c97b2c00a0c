"""Non-linear transient "contact-mass" model (USE_MODE 21-25), equations (140)-(170).

A contact body of mass mc and yaw inertia Ic sits on carcass springs/dampers (cx, kx), (cy, ky),
(cpsi, kpsi) under the rim; the road acts on it through the Magic Formula evaluated with its
own transient slips. States of one wheel (physical, W-axis, ISO):

    u, Vcx, kappa'   longitudinal deflection, contact-body sliding velocity, slip   (140),(143),(146)
    v, Vcy, alpha'   lateral                                                        (141),(144),(147)
    beta, psi_c'     yaw deflection and yaw rate of the contact body                (142),(145)
    phi_c, phi_F2, phi_1, phi_2   transient turn slips (USE_MODE 25 only)           (149)-(156)

ISO signs (docs/decisions.md): kappa' relaxes to -Vcx/|Vx| and alpha' to
(Vcy + Vx (beta_st - beta))/|Vx| (the spec's (146)/(147) are in Pacejka's z-down form); the
rotating-frame terms are mc(dVcx/dt - Vcy psi_c') and mc(dVcy/dt + Vcx psi_c'). For Vx < 0 the
Magic Formula sees the mirrored slips sgn(Vx)*kappa', sgn(Vx)*phi' (reverse rolling is the
mirror image of forward rolling). The wheel receives the carcass force cx u + kx du/dt (and
likewise y, yaw), which equals the road force in steady state.

The states are stiff (contact mass on the carcass spring: ~100 Hz; slip relaxation
sigma_c/|Vx| of a few ms). The local solver integrates them with the linearly implicit
(Rosenbrock-)Euler method, L-stable, with the Jacobian of the Magic Formula with respect to
kappa' and alpha' by finite differences once per step, and sub-steps of at most `h_max`.
"""
from __future__ import annotations

import math

import numpy as np

N_BASE, N_TURN = 8, 12
# state indices
U, VCX, KAP, V, VCY, ALP, BETA, PSID, PHC, PHF2, PH1, PH2 = range(12)

# The specification's example file (235/60R16): contact-patch dynamics used to scale defaults.
_EXAMPLE = dict(FNOMIN=4850.0, R0=0.344, MC=1.0, IC=0.05, CP=20319.0,
                ZETA_X=409.0 / (2.0 * math.sqrt(4.35e5 * 1.0)),
                ZETA_Y=320.8 / (2.0 * math.sqrt(1.665e5 * 1.0)),
                ZETA_P=11.9 / (2.0 * math.sqrt(20319.0 * 0.05)))


def half_contact_length(P, rho):
    """(162) a = pA1 R0 (rho/R0 + pA2 sqrt(rho/R0))."""
    R0 = P["UNLOADED_RADIUS"]
    r = max(rho, 0.0) / R0
    return P["PA1"] * R0 * (r + P["PA2"] * math.sqrt(r))


def contact_parameters(P) -> dict:
    """MC, IC, KX, KY, KP, CX, CY, CP from the file, or estimated (docs/parameters.md):
    CX, CY from (166)-(167) at FNOMIN, C = K / (sigma - a); MC, IC, CP scaled from the
    specification's example by FNOMIN and R0; dampers at the example's damping ratios."""
    Fz0, R0 = P["FNOMIN"], P["UNLOADED_RADIUS"]
    a0 = half_contact_length(P, Fz0 / P["VERTICAL_STIFFNESS"])
    load, size = Fz0 / _EXAMPLE["FNOMIN"], R0 / _EXAMPLE["R0"]
    Kx0 = abs(Fz0 * P["PKX1"] * P["LKX"])
    Ky0 = abs(P["PKY1"] * Fz0 * P["LFZO"] * math.sin(2.0 * math.atan(1.0 / P["PKY2"])) * P["LKY"]) \
        if P["PKY2"] else abs(P["PKY1"] * Fz0)
    sk0 = P["PTX1"] * R0 * P["LSGKP"]
    sa0 = (P["PTY1"] * math.sin(2.0 * math.atan(1.0 / P["PTY2"])) * R0 * P["LFZO"] * P["LSGAL"]
           if P["PTY2"] else 0.0)

    def spring(key, K, sigma):
        if P.get(key, 0.0) > 0.0:
            return P[key]
        return K / max(sigma - a0, 0.5 * a0) if K > 0.0 else 10.0 * Fz0 / R0

    out = {"MC": P.get("MC", 0.0) or _EXAMPLE["MC"] * load,
           "IC": P.get("IC", 0.0) or _EXAMPLE["IC"] * load * size * size,
           "CX": spring("CX", Kx0, sk0), "CY": spring("CY", Ky0, sa0),
           "CP": P.get("CP", 0.0) or _EXAMPLE["CP"] * load * size,
           "Kx0": Kx0, "Ky0": Ky0}
    out["KX"] = P.get("KX", 0.0) or 2.0 * _EXAMPLE["ZETA_X"] * math.sqrt(out["CX"] * out["MC"])
    out["KY"] = P.get("KY", 0.0) or 2.0 * _EXAMPLE["ZETA_Y"] * math.sqrt(out["CY"] * out["MC"])
    out["KP"] = P.get("KP", 0.0) or 2.0 * _EXAMPLE["ZETA_P"] * math.sqrt(out["CP"] * out["IC"])
    return out


class ContactMassState:
    """States of one wheel's contact body and its local solver."""

    def __init__(self, turn_slip: bool, h_max: float = 2.5e-3):
        self.n = N_TURN if turn_slip else N_BASE
        self.x = [0.0] * self.n
        self.h_max = h_max
        self.outputs = (0.0, 0.0, 0.0)      # carcass Fx, Fy, Mz of the last step
        self._prev_in = None                # inputs of the previous step (first-order hold)
        self.muy = 1.0                      # friction coefficient of the last evaluation
        self._M, self._M_key = None, None   # iteration matrix of the local solver
        self.moments = (0.0, 0.0)           # Mx, My of the last Magic Formula evaluation

    def relax_to_zero(self):
        self.x = [0.0] * self.n
        self._prev_in = None
        self._M = None

    def slips(self, Vx):
        """(kappa', alpha', phi'_F, phi'_M) as the Magic Formula sees them (mirrored for Vx<0)."""
        x, s = self.x, (-1.0 if Vx < 0.0 else 1.0)
        if self.n == N_TURN:
            phi_F = 2.0 * x[PHC] - x[PHF2]                                          # (155)
            phi_M = self._ep * x[PHC] + self._ep12 * (x[PH1] - x[PH2])              # (156)
        else:
            phi_F = phi_M = 0.0
        return s * x[KAP], x[ALP], s * phi_F, s * phi_M

    # -- model -----------------------------------------------------------------------
    def setup(self, P, C, rho, dfz, mf, inputs, phi_sat=math.inf):
        """Fix the per-step constants. mf(kappa, alpha, phi_F, phi_M) -> (Fx, Fy, Mz)
        physical road forces on the contact body; inputs = (Vx, Vsx, Vsy, psi_dot, spin_g)
        with spin_g = (1 - eps_gamma) Omega sin(gamma) (154); phi_sat: the turn slip at
        which the spin torque is saturated (see `rates`)."""
        self._P, self._mf, self._in = P, mf, inputs
        self._phi_sat = phi_sat
        if self._prev_in is None:
            self._prev_in = inputs
        a = max(half_contact_length(P, rho), 1e-4)
        self._sigma_c = max(P["BP3"] * a, 1e-4)                                     # (157)
        self._ep, self._ep12 = P["EP"], P["EP12"]
        self._mc, self._ic = C["MC"], C["IC"]
        self._kx, self._ky, self._kp = C["KX"], C["KY"], C["KP"]
        self._cx0 = C["CX"] * (1.0 + P.get("CXZ1", 0.0) * dfz + P.get("CXZ2", 0.0) * dfz * dfz)  # (168)
        self._cy0 = C["CY"] * (1.0 + P.get("CYZ1", 0.0) * dfz + P.get("CYZ2", 0.0) * dfz * dfz)  # (169)
        self._cp = C["CP"] * (1.0 + P.get("CPZ1", 0.0) * dfz)                       # (170)
        self._cxx, self._cyy = P.get("CXX1", 0.0), P.get("CYY1", 0.0)
        self._fz_ratio = P["FNOMIN"] / max(P["FNOMIN"] * (1.0 + dfz), 1e-9)

    def _stiff(self, kap, alp):
        cx = self._cx0 * (1.0 + self._cxx * (kap * self._fz_ratio) ** 2)          # (168)
        cy = self._cy0 * (1.0 + self._cyy * (alp * self._fz_ratio) ** 2)          # (169)
        return cx, cy

    def rates(self, x, F):
        """dx/dt for state x and road forces F = (Fx, Fy, Mz) on the contact body."""
        Vx, Vsx, Vsy, psi_dot, spin_g = self._in
        speed, sc = abs(Vx), self._sigma_c
        Fx, Fy, Mz = F
        cx, cy = self._stiff(x[KAP], x[ALP])
        du = x[VCX] - Vsx                                                            # (143)
        dv = x[VCY] - Vsy                                                            # (144)
        db = x[PSID] - psi_dot                                                       # (145)
        beta_st = Mz / self._cp                                                      # (153)
        d = [0.0] * len(x)
        d[U], d[V], d[BETA] = du, dv, db
        d[VCX] = (Fx - self._kx * du - cx * x[U]) / self._mc + x[VCY] * x[PSID]       # (140)
        d[VCY] = (Fy - self._ky * dv - cy * x[V]) / self._mc - x[VCX] * x[PSID]       # (141)
        d[PSID] = (Mz - self._kp * db - self._cp * x[BETA]) / self._ic               # (142)
        d[KAP] = (-x[VCX] - speed * x[KAP]) / sc                                     # (146)
        d[ALP] = (x[VCY] + Vx * (beta_st - x[BETA]) - speed * x[ALP]) / sc           # (147)
        if len(x) == N_TURN:
            spin = x[PSID] + spin_g                                                  # (154)
            # (149)-(152) relax with |Vx|; we add the rotation of the contact body over the
            # saturation turn slip, so that at standstill a patch turned beyond saturation
            # slides instead of storing turn slip without limit (docs/decisions.md)
            v_phi = speed + abs(x[PSID]) / self._phi_sat
            P = self._P
            for k, b in ((PHC, 1.0), (PHF2, P["BF2"]), (PH1, P["BP1"]), (PH2, P["BP2"])):
                d[k] = (spin - v_phi * x[k]) / max(b * sc, 1e-6)                     # (159)-(161)
        return d

    def forces(self, x, Vx):
        """Road forces (Fx, Fy, Mz) on the contact body for state x; the Magic Formula's
        Mx, My of that evaluation are kept in `self.moments`."""
        saved, self.x = self.x, x
        try:
            Fx, Fy, Mz, *M = self._mf(*self.slips(Vx))
        finally:
            self.x = saved
        self.moments = tuple(M) if M else (0.0, 0.0)
        return Fx, Fy, Mz

    def steady(self):
        """States in equilibrium with the inputs (zero slips and deflections at standstill)."""
        Vx, Vsx, Vsy, psi_dot, spin_g = self._in
        x = [0.0] * self.n
        speed = abs(Vx)
        x[VCX], x[VCY], x[PSID] = Vsx, Vsy, psi_dot
        if speed > 0.1:
            x[KAP], x[ALP] = -Vsx / speed, Vsy / speed
            if self.n == N_TURN:
                for k in (PHC, PHF2, PH1, PH2):
                    x[k] = (psi_dot + spin_g) / speed
        for _ in range(3):      # deflections follow the forces; beta_st = beta in equilibrium
            Fx, Fy, Mz = self.forces(x, Vx)
            cx, cy = self._stiff(x[KAP], x[ALP])
            x[U], x[V], x[BETA] = Fx / cx, Fy / cy, Mz / self._cp
        self.x = x
        self._prev_in = self._in
        self._M = None
        self.outputs = self._carcass(x)

    def _carcass(self, x):
        """Forces of the carcass springs and dampers on the rim (143)-(145)."""
        Vx, Vsx, Vsy, psi_dot, _ = self._in
        cx, cy = self._stiff(x[KAP], x[ALP])
        return (cx * x[U] + self._kx * (x[VCX] - Vsx), cy * x[V] + self._ky * (x[VCY] - Vsy),
                self._cp * x[BETA] + self._kp * (x[PSID] - psi_dot))

    def advance(self, dt: float):
        """Integrate over dt with linearly implicit Euler sub-steps, the inputs interpolated
        linearly from the previous step's to the new ones (first-order hold); returns the
        carcass (Fx, Fy, Mz) acting on the rim at the end of the step.

        The iteration matrix (I - h J)^-1 is kept while the slips, the speed and the step
        are nearly unchanged (a W-method only needs an approximate Jacobian), so a steady
        run costs one Magic Formula evaluation per sub-step."""
        n_sub = max(1, math.ceil(dt / self.h_max - 1e-9))
        h = dt / n_sub
        new, old = self._in, self._prev_in
        Vx = new[0]
        x = self.x
        key = (h, x[KAP], x[ALP], Vx, self._sigma_c)
        if self._M is None or not self._close(key, self._M_key):
            J = self._jacobian(x, self.forces(x, Vx), Vx)
            self._M, self._M_key = np.linalg.inv(np.eye(self.n) - h * J), key
        M = self._M
        for k in range(1, n_sub + 1):
            w = k / n_sub
            self._in = tuple(a + w * (b - a) for a, b in zip(old, new))
            d = self.rates(x, self.forces(x, self._in[0]))
            step = M.dot(np.array(d) * h)
            x = [xi + si for xi, si in zip(x, step.tolist())]
        self._in = self._prev_in = new
        self.x = x
        self.outputs = self._carcass(x)
        return self.outputs

    @staticmethod
    def _close(a, b) -> bool:
        h, k, al, vx, sc = a
        h0, k0, al0, vx0, sc0 = b
        return (h == h0 and abs(k - k0) < 2e-3 and abs(al - al0) < 2e-3
                and abs(vx - vx0) <= 0.02 * max(abs(vx0), 1.0) and abs(sc - sc0) <= 0.01 * sc0)

    def _jacobian(self, x, F, Vx):
        """d(rates)/dx: the linear parts analytically, the road forces' dependence on kappa'
        and alpha' by finite differences (2 Magic Formula evaluations); the turn-slip states'
        effect on the forces and the slip dependence of cx, cy (168)-(169) are left out
        (a W-method: the Jacobian only has to be close for stability)."""
        n = self.n
        J = np.zeros((n, n))
        speed, sc = abs(Vx), self._sigma_c
        mc, ic, cp = self._mc, self._ic, self._cp
        cx, cy = self._stiff(x[KAP], x[ALP])
        dF = []
        for j in (KAP, ALP):
            xj = list(x)
            hj = 1e-7 if abs(x[j]) < 1.0 else 1e-7 * abs(x[j])
            xj[j] += hj
            Fj = self.forces(xj, Vx)
            dF.append([(a - b) / hj for a, b in zip(Fj, F)])
        (dFx_k, dFy_k, dMz_k), (dFx_a, dFy_a, dMz_a) = dF
        J[U, VCX] = J[V, VCY] = J[BETA, PSID] = 1.0
        J[VCX, U], J[VCX, VCX], J[VCX, VCY], J[VCX, PSID] = -cx / mc, -self._kx / mc, x[PSID], x[VCY]
        J[VCX, KAP], J[VCX, ALP] = dFx_k / mc, dFx_a / mc
        J[VCY, V], J[VCY, VCY], J[VCY, VCX], J[VCY, PSID] = -cy / mc, -self._ky / mc, -x[PSID], -x[VCX]
        J[VCY, KAP], J[VCY, ALP] = dFy_k / mc, dFy_a / mc
        J[PSID, BETA], J[PSID, PSID] = -cp / ic, -self._kp / ic
        J[PSID, KAP], J[PSID, ALP] = dMz_k / ic, dMz_a / ic
        J[KAP, VCX], J[KAP, KAP] = -1.0 / sc, -speed / sc
        J[ALP, VCY], J[ALP, BETA] = 1.0 / sc, -Vx / sc
        J[ALP, ALP] = -speed / sc + Vx * dMz_a / (cp * sc)
        J[ALP, KAP] = Vx * dMz_k / (cp * sc)
        if n == N_TURN:
            P = self._P
            v_phi = speed + abs(x[PSID]) / self._phi_sat
            for k, b in ((PHC, 1.0), (PHF2, P["BF2"]), (PH1, P["BP1"]), (PH2, P["BP2"])):
                sk = max(b * sc, 1e-6)
                J[k, PSID], J[k, k] = 1.0 / sk, -v_phi / sk
        return J
