"""`make demo`: the shipped default tire over a slip sweep, printed as tables."""
from __future__ import annotations

import argparse
import sys

import numpy as np

import pac2002_ros as pac


def _table(title, head, rows):
    print(f"\n{title}")
    print("  ".join(f"{h:>10}" for h in head))
    for row in rows:
        print("  ".join(f"{v:>10.4g}" for v in row))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("tir", nargs="?", default=None, help="property file (default: shipped 235/60R16)")
    args = ap.parse_args(argv)
    path = args.tir or pac.default_tir_path()
    try:
        tp = pac.load_tire(path)
    except (pac.TirError, pac.ParameterError) as e:
        print(f"pac2002-demo: {e}", file=sys.stderr)
        return 2
    P = tp.p
    Fz0 = P["FNOMIN"]
    print(f"PAC2002 tire {path}")
    print(f"  FNOMIN {Fz0:.0f} N, R0 {P['UNLOADED_RADIUS']:.3f} m, USE_MODE {tp.use_mode}, "
          f"combined slip: {'friction ellipse' if tp.friction_ellipse else 'cosine weighting'}")

    kappa = np.array([-0.5, -0.2, -0.1, -0.05, -0.02, 0.0, 0.02, 0.05, 0.1, 0.2, 0.5])
    loads = np.array([0.5, 1.0, 1.5]) * Fz0
    r = pac.steady_state(tp, loads[:, None], kappa[None, :], 0.0, use_mode=4)
    _table("Fx [N] (pure longitudinal slip, gamma = 0); columns: kappa, rows: Fz",
           ["Fz \\ kappa"] + [f"{k:+.2f}" for k in kappa],
           [[fz, *fx] for fz, fx in zip(loads, r.Fx)])

    alpha_deg = np.array([-10, -6, -3, -1, 0, 1, 3, 6, 10], dtype=float)
    alpha = np.radians(alpha_deg)
    r = pac.steady_state(tp, Fz0, 0.0, alpha, use_mode=4)
    _table(f"Pure cornering at Fz = {Fz0:.0f} N",
           ["alpha[deg]", "Fy[N]", "Mz[Nm]", "Mx[Nm]", "trail[m]"],
           zip(alpha_deg, r.Fy, r.Mz, r.Mx, r.t))

    r = pac.steady_state(tp, Fz0, kappa[None, :], np.radians([2.0, 6.0])[:, None], use_mode=4)
    _table("Combined slip: Fx [N] / Fy [N] at alpha = 2 and 6 deg",
           ["kappa", "Fx(2deg)", "Fy(2deg)", "Fx(6deg)", "Fy(6deg)"],
           zip(kappa, r.Fx[0], r.Fy[0], r.Fx[1], r.Fy[1]))

    r0 = pac.steady_state(tp, Fz0, 0.0, 0.0)
    print(f"\nAt Fz = {Fz0:.0f} N: Kx = {float(r0.Kx):.4g} N, Ky = {float(r0.Ky):.4g} N/rad, "
          f"mu_x = {float(r0.mux):.3f}, mu_y = {float(r0.muy):.3f}, "
          f"sigma_kappa = {float(r0.sigma_kappa):.3f} m, sigma_alpha = {float(r0.sigma_alpha):.3f} m, "
          f"rolling resistance My = {float(r0.My):.2f} Nm")
    return 0


if __name__ == "__main__":
    sys.exit(main())
