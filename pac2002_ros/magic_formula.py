"""Steady-state Magic Formula of PAC2002: equations (14)-(120), one forward-rolling tire.

Every function takes the parameter dict `P` (see params.py), inputs that broadcast, and a
math namespace `xp` (xp.NP for numpy arrays, xp.SCALAR for floats). Inputs here are already
clipped to the validity ranges, Fz > 0 and the tire rolls forward; steady_state.py handles
clipping, low speed, reverse rolling and output selection. Interpretation choices are in
docs/decisions.md.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from .xp import nonzero

HALF_PI = 0.5 * math.pi
TWO_OVER_PI = 2.0 / math.pi


def mf_sin(B, C, D, E, x, xp):
    """(14) Y = D sin[C arctan{Bx - E(Bx - arctan Bx)}]."""
    Bx = B * x
    return D * xp.sin(C * xp.atan(Bx - E * (Bx - xp.atan(Bx))))


def mf_cos(B, C, D, E, x, xp):
    """(15) Y = D cos[C arctan{Bx - E(Bx - arctan Bx)}]."""
    Bx = B * x
    return D * xp.cos(C * xp.atan(Bx - E * (Bx - xp.atan(Bx))))


class Load(NamedTuple):
    Fz: object
    dfz: object      # (16)
    dpi: object      # (17)
    Fz0p: float      # F'z0 = LFZO FNOMIN


def load_terms(P, Fz, pressure):
    """(16)-(17): normalised load and pressure increments."""
    Fz0p = P["FNOMIN"] * P["LFZO"]
    dfz = (Fz - Fz0p) / Fz0p
    p0 = P.get("IP_NOM", 0.0) * P["LIP"]
    dpi = (pressure - p0) / p0 if p0 > 0.0 else 0.0 * Fz
    return Load(Fz, dfz, dpi, Fz0p)


class Zeta(NamedTuple):
    """Turn-slip reduction factors; all 1 (and z0 = 1) without turn slip."""
    z0: object = 1.0
    z1: object = 1.0
    z2: object = 1.0
    z3: object = 1.0
    z5: object = 1.0
    z6: object = 1.0
    eps_gamma: object = 0.0


NO_TURN_SLIP = Zeta()


def turn_slip_zeta(P, L: Load, kappa, alpha, phi, xp) -> Zeta:
    """(60)-(64), (68), (73), (77): the factors that need no Fy/Mz intermediates."""
    R0 = P["UNLOADED_RADIUS"]
    dfz = L.dfz
    Bxp = P["PDXP1"] * (1.0 + P["PDXP2"] * dfz) * xp.cos(xp.atan(P["PDXP3"] * kappa))    # (61)
    z1 = xp.cos(xp.atan(Bxp * R0 * phi))                                                   # (60)
    Byp = P["PDYP1"] * (1.0 + P["PDYP2"] * dfz) * xp.cos(xp.atan(P["PDYP3"] * xp.tan(alpha)))  # (63)
    R0phi = R0 * abs(phi)
    z2 = xp.cos(xp.atan(Byp * (R0phi + P["PDYP4"] * xp.sqrt(R0phi))))                      # (62)
    z3 = xp.cos(xp.atan(P["PKYP1"] * R0 * R0 * phi * phi))                                 # (64)
    z5 = xp.cos(xp.atan(P["QDTP1"] * R0 * phi))                                            # (73)
    z6 = xp.cos(xp.atan(P["QBRP1"] * R0 * phi))                                            # (77)
    return Zeta(0.0, z1, z2, z3, z5, z6, camber_reduction(P, dfz))


def camber_reduction(P, dfz):
    """(68) eps_gamma = pecp1 (1 + pecp2 dfz)."""
    return P["PECP1"] * (1.0 + P["PECP2"] * dfz)


class Longitudinal(NamedTuple):
    Fx0: object
    Kx: object
    Dx: object
    mux: object
    SHx: object
    SVx: object


def pure_longitudinal(P, L: Load, kappa, gamma, Z: Zeta, xp) -> Longitudinal:
    """(19)-(29): longitudinal force at pure slip."""
    Fz, dfz, dpi = L.Fz, L.dfz, L.dpi
    gamma_x = gamma * P["LGAX"]                                                            # (21)
    SHx = (P["PHX1"] + P["PHX2"] * dfz) * P["LHX"]                                         # (28)
    kappa_x = kappa + SHx                                                                  # (20)
    Cx = P["PCX1"] * P["LCX"]                                                              # (22)
    mux = ((P["PDX1"] + P["PDX2"] * dfz) * (1.0 + P["PPX3"] * dpi + P["PPX4"] * dpi * dpi)
           * (1.0 - P["PDX3"] * gamma_x * gamma_x) * P["LMUX"])                            # (24)
    Dx = mux * Fz * Z.z1                                                                   # (23)
    Ex = xp.minimum((P["PEX1"] + P["PEX2"] * dfz + P["PEX3"] * dfz * dfz)
                    * (1.0 - P["PEX4"] * xp.sign(kappa_x)) * P["LEX"], 1.0)                # (25)
    Kx = (Fz * (P["PKX1"] + P["PKX2"] * dfz) * xp.exp(P["PKX3"] * dfz)
          * (1.0 + P["PPX1"] * dpi + P["PPX2"] * dpi * dpi) * P["LKX"])                    # (26)
    Bx = Kx / nonzero(Cx * Dx, xp)                                                         # (27)
    SVx = Fz * (P["PVX1"] + P["PVX2"] * dfz) * P["LVX"] * P["LMUX"] * Z.z1                 # (29)
    Fx0 = mf_sin(Bx, Cx, Dx, Ex, kappa_x, xp) + SVx                                        # (19)
    return Longitudinal(Fx0, Kx, Dx, mux, SHx, SVx)


class Lateral(NamedTuple):
    Fy0: object
    Ky: object
    Ky0: object
    By: object
    Cy: object
    Dy: object
    muy: object
    SHy: object
    SVy: object
    SVyg: object


def pure_lateral(P, L: Load, alpha, gamma, Z: Zeta, turn_slip: bool, phi, xp) -> Lateral:
    """(31)-(44), with (65)-(69) for the spin shift when turn slip is on."""
    Fz, dfz, dpi, Fz0p = L
    R0 = P["UNLOADED_RADIUS"]
    gamma_y = gamma * P["LGAY"]                                                            # (33)
    Cy = P["PCY1"] * P["LCY"]                                                              # (34)
    muy = ((P["PDY1"] + P["PDY2"] * dfz) * (1.0 + P["PPY3"] * dpi + P["PPY4"] * dpi * dpi)
           * (1.0 - P["PDY3"] * gamma_y * gamma_y) * P["LMUY"])                            # (36)
    Dy = muy * Fz * Z.z2                                                                   # (35)
    Ky0 = (P["PKY1"] * Fz0p * (1.0 + P["PPY1"] * dpi)
           * xp.sin(2.0 * xp.atan(Fz / nonzero(P["PKY2"] * Fz0p * (1.0 + P["PPY2"] * dpi), xp)))
           * P["LKY"])                                                                     # (38)
    Ky = Ky0 * (1.0 - P["PKY3"] * abs(gamma_y)) * Z.z3                                     # (39)
    cam = (P["PVY3"] + P["PVY4"] * dfz) * gamma_y * P["LKG"]
    SVyg = Fz * cam * P["LMUY"] * Z.z2                                                     # (43)
    SVy = Fz * ((P["PVY1"] + P["PVY2"] * dfz) * P["LVY"] + cam) * P["LMUY"] * Z.z2        # (42)
    SHy = (P["PHY1"] + P["PHY2"] * dfz) * P["LHY"] + P["PHY3"] * gamma_y * P["LKG"] * Z.z0  # (41)
    if turn_slip:
        Kyg0 = (P["PHY3"] * Ky0 + Fz * (P["PVY3"] + P["PVY4"] * dfz)) * P["LKG"]           # (44)
        KyRp0 = Kyg0 / nonzero(1.0 - Z.eps_gamma, xp)                                      # (67)
        CHyp = P["PHYP1"]                                                                  # (66)
        DHyp = P["PHYP2"] + P["PHYP3"] * dfz      # sgn(Vx) = +1: forward-rolling evaluation
        BHyp = KyRp0 / nonzero(CHyp * DHyp * Ky0, xp)
        SHyp = mf_sin(BHyp, CHyp, DHyp, P["PHYP4"], R0 * phi, xp)                          # (65)
        SHy = SHy + SHyp - SVyg / nonzero(Ky, xp)                                          # (69): z4 - 1
    alpha_y = alpha + SHy                                                                  # (32)
    Ey = xp.minimum((P["PEY1"] + P["PEY2"] * dfz)
                    * (1.0 - (P["PEY3"] + P["PEY4"] * gamma_y) * xp.sign(alpha_y)) * P["LEY"], 1.0)  # (37)
    By = Ky / nonzero(Cy * Dy, xp)                                                         # (40)
    Fy0 = mf_sin(By, Cy, Dy, Ey, alpha_y, xp) + SVy                                        # (31)
    return Lateral(Fy0, Ky, Ky0, By, Cy, Dy, muy, SHy, SVy, SVyg)


class Aligning(NamedTuple):
    """Pneumatic-trail and residual-moment functions of (46)-(58), ready to evaluate."""
    Bt: object
    Ct: float
    Dt: object
    Et0: object      # qEz1 + qEz2 dfz + qEz3 dfz^2
    Et1: object      # qEz4 + qEz5 gamma_z
    SHt: object
    Br: object
    Cr: object
    Dr: object
    SHf: object
    cos_alpha: object


def aligning_terms(P, L: Load, alpha, gamma, Lat: Lateral, Z: Zeta, z7, z8, xp) -> Aligning:
    """(47)-(58): coefficients of the trail t and residual moment Mzr."""
    Fz, dfz, dpi, Fz0p = L
    R0 = P["UNLOADED_RADIUS"]
    gamma_z = gamma * P["LGAZ"]                                                            # (51)
    ky_over_mu = P["LKY"] / nonzero(P["LMUY"], xp)
    Bt = ((P["QBZ1"] + P["QBZ2"] * dfz + P["QBZ3"] * dfz * dfz)
          * (1.0 + P["QBZ4"] * gamma_z + P["QBZ5"] * abs(gamma_z)) * ky_over_mu)          # (52)
    Ct = P["QCZ1"]                                                                         # (53)
    Dt = (Fz * (P["QDZ1"] + P["QDZ2"] * dfz) * (1.0 - P["QPZ1"] * dpi)
          * (1.0 + P["QDZ3"] * gamma_z + P["QDZ4"] * gamma_z * gamma_z)
          * (R0 / Fz0p) * P["LTR"] * Z.z5)                                                 # (54)
    Et0 = P["QEZ1"] + P["QEZ2"] * dfz + P["QEZ3"] * dfz * dfz                              # (55)
    Et1 = P["QEZ4"] + P["QEZ5"] * gamma_z
    SHt = P["QHZ1"] + P["QHZ2"] * dfz + (P["QHZ3"] + P["QHZ4"] * dfz) * gamma_z            # (56)
    Br = (P["QBZ9"] * ky_over_mu + P["QBZ10"] * Lat.By * Lat.Cy) * Z.z6                    # (57)
    Dr = (Fz * ((P["QDZ6"] + P["QDZ7"] * dfz) * P["LRES"]
                + (P["QDZ8"] + P["QDZ9"] * dfz) * (1.0 + P["QPZ2"] * dpi) * gamma_z)
          * R0 * P["LMUY"] + z8 - 1.0)                                                     # (58)
    SHf = Lat.SHy + Lat.SVy / nonzero(Lat.Ky, xp)                                          # (50)
    return Aligning(Bt, Ct, Dt, Et0, Et1, SHt, Br, z7, Dr, SHf, xp.cos(alpha))


def trail(A: Aligning, a_t, xp):
    """(46)/(102): pneumatic trail t(a_t), Et evaluated at the same argument (55)."""
    Bta = A.Bt * a_t
    Et = xp.minimum(A.Et0 * (1.0 + A.Et1 * TWO_OVER_PI * xp.atan(Bta * A.Ct)), 1.0)
    return A.Dt * xp.cos(A.Ct * xp.atan(Bta - Et * (Bta - xp.atan(Bta)))) * A.cos_alpha


def residual_moment(A: Aligning, a_r, xp):
    """(48)/(104): Mzr(a_r) = Dr cos[Cr arctan(Br a_r)] cos(alpha)."""
    return A.Dr * xp.cos(A.Cr * xp.atan(A.Br * a_r)) * A.cos_alpha


def spin_moment_shape(P, L: Load, muy, eps_gamma, xp):
    """(72), (74)-(76): Mz_phi_inf, and C, D, B of the peak spin torque D_rphi."""
    Fz, dfz = L.Fz, L.dfz
    R0 = P["UNLOADED_RADIUS"]
    Mz_inf = P["QCRP1"] * muy * R0 * Fz * xp.sqrt(Fz / P["FNOMIN"])                      # (74)
    CDrp = P["QDRP1"]
    DDrp = Mz_inf / nonzero(math.sin(HALF_PI * CDrp), xp)                                  # (72)
    Kzgr0 = Fz * R0 * (P["QDZ8"] + P["QDZ9"] * dfz)                                        # (76)
    BDrp = Kzgr0 / nonzero(CDrp * DDrp * (1.0 - eps_gamma), xp)                            # (75)
    return Mz_inf, CDrp, DDrp, BDrp


def spin_moment_factors(P, L: Load, phi, muy, Gyk, eps_gamma, xp):
    """(70)-(79): zeta7 and zeta8 of the residual (spin) moment."""
    R0 = P["UNLOADED_RADIUS"]
    Mz_inf, CDrp, DDrp, BDrp = spin_moment_shape(P, L, muy, eps_gamma, xp)
    Drp = mf_sin(BDrp, CDrp, DDrp, P["QDRP2"], R0 * phi, xp)                               # (71)
    z8 = 1.0 + Drp                                                                         # (70)
    Mz_90 = Mz_inf * TWO_OVER_PI * xp.atan(P["QCRP2"] * R0 * abs(phi)) * Gyk              # (78)
    z7 = TWO_OVER_PI * xp.acos(xp.clip(Mz_90 / nonzero(abs(DDrp), xp), -1.0, 1.0))         # (79)
    return z7, z8


def weight_x(P, L: Load, kappa, alpha, xp):
    """(81)-(88): G_xalpha."""
    Bxa = P["RBX1"] * xp.cos(xp.atan(P["RBX2"] * kappa)) * P["LXAL"]                       # (83)
    Cxa = P["RCX1"]                                                                        # (84)
    Exa = xp.minimum(P["REX1"] + P["REX2"] * L.dfz, 1.0)                                   # (86)
    SHxa = P["RHX1"]                                                                       # (87)
    return (mf_cos(Bxa, Cxa, 1.0, Exa, alpha + SHxa, xp)                                   # (82), (88)
            / nonzero(mf_cos(Bxa, Cxa, 1.0, Exa, SHxa, xp), xp))


def weight_y(P, L: Load, kappa, alpha, gamma, muy, xp):
    """(91)-(99): G_ykappa and the kappa-induced side force S_Vykappa."""
    Byk = P["RBY1"] * xp.cos(xp.atan(P["RBY2"] * (alpha - P["RBY3"]))) * P["LYKA"]         # (92)
    Cyk = P["RCY1"]                                                                        # (93)
    Eyk = xp.minimum(P["REY1"] + P["REY2"] * L.dfz, 1.0)                                   # (95)
    SHyk = P["RHY1"] + P["RHY2"] * L.dfz                                                   # (96)
    Gyk = (mf_cos(Byk, Cyk, 1.0, Eyk, kappa + SHyk, xp)                                    # (91), (99)
           / nonzero(mf_cos(Byk, Cyk, 1.0, Eyk, SHyk, xp), xp))
    DVyk = (muy * L.Fz * (P["RVY1"] + P["RVY2"] * L.dfz + P["RVY3"] * gamma)
            * xp.cos(xp.atan(P["RVY4"] * alpha)))                                          # (98)
    SVyk = DVyk * xp.sin(P["RVY5"] * xp.atan(P["RVY6"] * kappa)) * P["LVYKA"]              # (97)
    return Gyk, SVyk


def friction_ellipse(Fx0, Fy0, kappa, alpha, Lon: Longitudinal, Lat: Lateral, Fz, xp):
    """(112)-(120) with the magnitude form of docs/decisions.md (no sign reversal, no 0/0)."""
    kc = kappa + Lon.SHx + Lon.SVx / nonzero(Lon.Kx, xp)                                   # (112)
    ac = xp.sin(alpha + Lat.SHy + Lat.SVy / nonzero(Lat.Ky, xp))                           # (113)-(114)
    mux_act = (Fx0 - Lon.SVx) / Fz                                                         # (116)
    muy_act = (Fy0 - Lat.SVy) / Fz
    mux_max = nonzero(Lon.Dx / Fz, xp)                                                     # (117)
    muy_max = nonzero(Lat.Dy / Fz, xp)
    ax = mux_act * ac / muy_max
    ay = muy_act * kc / mux_max
    den_x = xp.sqrt(kc * kc + ax * ax)
    den_y = xp.sqrt(ac * ac + ay * ay)
    gx = xp.where(den_x == 0.0, 1.0, abs(kc) / xp.where(den_x == 0.0, 1.0, den_x))         # (118), (120)
    gy = xp.where(den_y == 0.0, 1.0, abs(ac) / xp.where(den_y == 0.0, 1.0, den_y))         # (119), (120)
    return Fx0 * gx, Fy0 * gy


def overturning_moment(P, L: Load, Fy, gamma, xp):
    """(109)."""
    Fz, dfz, dpi, Fz0p = L
    fy = Fy / Fz0p
    return (P["UNLOADED_RADIUS"] * Fz * (
        P["QSX1"] * P["LVMX"]
        - P["QSX2"] * gamma * (1.0 + P["QPX1"] * dpi)
        + P["QSX3"] * fy
        + P["QSX4"] * xp.cos(P["QSX5"] * xp.atan((P["QSX6"] * Fz / Fz0p) ** 2))
        * xp.sin(P["QSX7"] * gamma + P["QSX8"] * xp.atan(P["QSX9"] * fy))
        + P["QSX10"] * xp.atan(P["QSX11"] * Fz / Fz0p) * gamma) * P["LMX"])


def rolling_resistance(P, L: Load, Fx, Vx, gamma, pressure, fittyp: int, Lon: Longitudinal):
    """(110), or (111) for FITTYP 5 files without QSY1/QSY2. Vx >= 0 here."""
    R0 = P["UNLOADED_RADIUS"]
    if fittyp == 5 and P.get("QSY1", 0.0) == 0.0 and P.get("QSY2", 0.0) == 0.0:
        return R0 * (Lon.SVx + Lon.Kx * Lon.SHx)                                           # (111)
    Fz = L.Fz
    Fz0 = P["FNOMIN"]
    v = Vx / P["LONGVL"]
    p0 = P.get("IP_NOM", 0.0)
    g2 = gamma * gamma
    My = -R0 * Fz * P["LMY"] * (
        P["QSY1"] + P["QSY2"] * Fx / Fz0 + P["QSY3"] * abs(v) + P["QSY4"] * v ** 4
        + P["QSY5"] * g2 + P["QSY6"] * Fz / Fz0 * g2)                                      # (110)
    if P.get("QSY7", 0.0) != 0.0:
        My = My * (Fz / Fz0) ** P["QSY7"]
    if P.get("QSY8", 0.0) != 0.0 and p0 > 0.0:
        My = My * (pressure / p0) ** P["QSY8"]
    return My


def relaxation_lengths(P, L: Load, gamma, xp):
    """(131) sigma_kappa and (132) sigma_alpha."""
    Fz, dfz, dpi, Fz0p = L
    R0 = P["UNLOADED_RADIUS"]
    sk = (Fz * (P["PTX1"] + P["PTX2"] * dfz) * xp.exp(P["PTX3"] * dfz)
          * (R0 / Fz0p) * P["LSGKP"])                                                      # (131)
    sa = (P["PTY1"] * xp.sin(2.0 * xp.atan(Fz / nonzero(P["PTY2"] * P["FNOMIN"] * P["LFZO"], xp)))
          * (1.0 - P["PKY3"] * abs(gamma * P["LGAY"])) * R0 * P["LFZO"] * P["LSGAL"])      # (132)
    return sk, sa
