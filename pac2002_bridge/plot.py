"""`pac2002-plot`: PNG plots of a tire (characteristic curves) and of a recorded node run.

    pac2002-plot curves [TIRFILE] --out DIR [--use-mode N]
        fx_kappa.png   Fx(kappa) at 0.5, 1, 1.5 x FNOMIN (gamma 0) and at cambers 0, +-4 deg
        fy_alpha.png   Fy(alpha) at those loads and cambers
        mz_alpha.png   Mz(alpha) likewise
        combined.png   Fy against Fx (kappa swept) at several slip angles: the friction "circle"
        step_response.png  time-domain Tire: Fy after a 1 deg step steer against the distance
                           rolled, the 63 % point and the model's sigma_alpha
        parking.png    time-domain Tire in USE_MODE 25 (contact mass, turn slip): Mz against
                       the steer angle of a sine steer at standstill, the parking torque loop
      Steady-state curves come from `pac2002_ros.steady_state` (combined slip, USE_MODE 4
      unless --use-mode), the time-domain ones from `pac2002_ros.tire.Tire` driven by the
      virtual rig (`pac2002_ros.manoeuvres`).
    pac2002-plot bag OUT_BAG --out DIR
        forces.png     per wheel W-axis Fx, Fy, Fz, Mz (wheels/<name>/contact_wrench; else the
                       wheel-centre wrench) against the header stamp (the input's time)
        slips.png      kappa, alpha, gamma, Vx (wheels/<name>/slip); slip arrays have no header:
                       the k-th of a wheel belongs to its k-th wrench (same order on the wire)

matplotlib is optional (`pip install matplotlib`, or the package's `plot` extra): it is
imported only when plotting, with the Agg backend (files only, no display).
"""
from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

import numpy as np


class PlotError(RuntimeError):
    """Plotting is impossible (matplotlib missing, nothing to plot)."""


def pyplot():
    """matplotlib.pyplot with the Agg backend, or PlotError with what to install."""
    try:
        import matplotlib
    except ImportError:
        raise PlotError("matplotlib is not installed: pip install matplotlib "
                        "(or pip install '.[plot]')") from None
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    return plt


def _flat_limits(ax, arrays, half_span=1.0):
    """A panel whose data are constant (to round-off) gets limits +-half_span around it,
    instead of an axis magnifying 1e-15 noise."""
    vals = [np.asarray(a, float) for a in arrays if np.size(a)]
    if not vals:
        return
    lo, hi = min(float(v.min()) for v in vals), max(float(v.max()) for v in vals)
    if hi - lo <= 1e-9 * max(1.0, abs(hi), abs(lo)):
        mid = 0.5 * (hi + lo)
        mid = 0.0 if abs(mid) < 1e-9 else mid
        ax.set_ylim(mid - half_span, mid + half_span)


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt
    plt.close(fig)
    return path


# ---------------------------------------------------------------------------- curves
def curves(tir=None, out_dir=".", use_mode: int | None = 4, time_domain: bool = True) -> list[Path]:
    """Characteristic curves of a property file (None: the shipped default) as PNG files."""
    import pac2002_ros as pac
    plt = pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = Path(tir) if tir is not None else pac.default_tir_path()
    tp = pac.load_tire(path)
    P = tp.p
    Fz0 = P["FNOMIN"]
    loads = [0.5 * Fz0, Fz0, 1.5 * Fz0]
    cambers = [-4.0, 0.0, 4.0]
    kappa = np.linspace(-0.4, 0.4, 401)
    alpha_deg = np.linspace(-15.0, 15.0, 301)
    alpha = np.radians(alpha_deg)
    title = f"{path.name} (USE_MODE {use_mode if use_mode is not None else tp.use_mode})"

    def ss(Fz, k, a, g):
        return pac.steady_state(tp, Fz, k, a, g, use_mode=use_mode)

    files = []
    # Fx(kappa)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for Fz in loads:
        a1.plot(kappa, ss(Fz, kappa, 0.0, 0.0).Fx, label=f"Fz = {Fz:.0f} N")
    for g in cambers:
        a2.plot(kappa, ss(Fz0, kappa, 0.0, math.radians(g)).Fx, label=f"gamma = {g:+.0f} deg")
    for a, sub in ((a1, "gamma = 0"), (a2, f"Fz = {Fz0:.0f} N")):
        a.set_xlabel("slip ratio kappa [-]")
        a.set_title(f"Fx(kappa), alpha = 0, {sub}")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    a1.set_ylabel("Fx [N]")
    fig.suptitle(title, fontsize=9)
    files.append(_save(fig, out / "fx_kappa.png"))

    # Fy(alpha), Mz(alpha)
    for key, ylabel, fname in (("Fy", "Fy [N]", "fy_alpha.png"), ("Mz", "Mz [Nm]", "mz_alpha.png")):
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
        for Fz in loads:
            a1.plot(alpha_deg, getattr(ss(Fz, 0.0, alpha, 0.0), key), label=f"Fz = {Fz:.0f} N")
        for g in cambers:
            a2.plot(alpha_deg, getattr(ss(Fz0, 0.0, alpha, math.radians(g)), key),
                    label=f"gamma = {g:+.0f} deg")
        for a, sub in ((a1, "gamma = 0"), (a2, f"Fz = {Fz0:.0f} N")):
            a.set_xlabel("slip angle alpha [deg]")
            a.set_title(f"{key}(alpha), kappa = 0, {sub}")
            a.grid(True, alpha=0.3)
            a.legend(fontsize=8)
        a1.set_ylabel(ylabel)
        fig.suptitle(title + "  (ISO: positive alpha gives negative Fy)", fontsize=9)
        files.append(_save(fig, out / fname))

    # combined slip
    fig, ax = plt.subplots(figsize=(5.8, 5.2))
    for a_deg in (1.0, 2.0, 4.0, 8.0):
        r = ss(Fz0, kappa, math.radians(a_deg), 0.0)
        ax.plot(r.Fx, r.Fy, label=f"alpha = {a_deg:g} deg")
    ax.set_xlabel("Fx [N]")
    ax.set_ylabel("Fy [N]")
    ax.set_title(f"combined slip, kappa -0.4..0.4, Fz = {Fz0:.0f} N", fontsize=9)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    files.append(_save(fig, out / "combined.png"))

    if time_domain:
        files.append(step_response(path, out / "step_response.png"))
        files.append(parking_loop(path, out / "parking.png"))
    return files


def step_response(tir, png, alpha_deg: float = 1.0, speed: float = 15.0) -> Path:
    """Fy after a step steer, time-domain Tire (the file's USE_MODE), against distance."""
    import pac2002_ros as pac
    from pac2002_ros import manoeuvres as mv
    from pac2002_ros.tire import Tire
    plt = pyplot()
    m = mv.step_steer(alpha=math.radians(alpha_deg), t_step=0.2, speed=speed, duration=0.8,
                      rate=1000.0, wheels="single", tir=tir)
    tire = Tire(tir, sides=m.sides)
    Fy = np.array([tire.step(m.wheel_input(k), m.dt(k)).Fy[0] for k in range(len(m))])
    s = m.travel - m.travel[np.searchsorted(m.t, 0.2 - 1e-9)]
    fit = relaxation_length(s, Fy, 0.0)
    tp = pac.load_tire(tir)
    sig = float(pac.steady_state(tp, float(m.Fz[0, 0]), 0.0, math.radians(alpha_deg)).sigma_alpha)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(s, Fy, label="Fy")
    if fit is not None:
        ax.axhline(0.63 * fit["steady"], color="gray", ls=":", lw=1)
        ax.axvline(fit["length"], color="C1", ls="--", lw=1,
                   label=f"63 % at {fit['length']:.3f} m")
    ax.axvline(sig, color="C2", ls=":", lw=1, label=f"sigma_alpha (model) {sig:.3f} m")
    ax.set_xlim(-0.5, s[-1])
    ax.set_xlabel("distance rolled after the step [m]")
    ax.set_ylabel("Fy [N]")
    ax.set_title(f"step steer {alpha_deg:g} deg at {speed:g} m/s, Fz = {m.Fz[0, 0]:.0f} N, "
                 f"USE_MODE {tire.use_mode}", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, Path(png))


def parking_loop(tir, png, use_mode: int = 25) -> Path:
    """Mz against the steer angle of a sine steer at standstill (contact-mass model)."""
    from pac2002_ros import manoeuvres as mv
    from pac2002_ros.tire import Tire
    plt = pyplot()
    m = mv.parking(amplitude=math.radians(15.0), frequency=0.5, duration=4.0, rate=1000.0,
                   wheels="single", tir=tir)
    tire = Tire(tir, sides=m.sides, use_mode=use_mode)
    Mz = np.array([tire.step(m.wheel_input(k), m.dt(k)).Mz[0] for k in range(len(m))])
    fig, ax = plt.subplots(figsize=(6, 4.6))
    ax.plot(np.degrees(m.steer[:, 0]), Mz)
    ax.set_xlabel("steer angle psi [deg]")
    ax.set_ylabel("Mz [Nm]")
    ax.set_title(f"parking: sine steer 15 deg, 0.5 Hz at standstill, Fz = {m.Fz[0, 0]:.0f} N, "
                 f"USE_MODE {use_mode}", fontsize=9)
    ax.grid(True, alpha=0.3)
    return _save(fig, Path(png))


def relaxation_length(s, Fy, s_step: float = 0.0, steady_from: float = 0.8):
    """Fit of a step response: steady Fy = mean over the last (1 - steady_from) of the
    samples after the step; length = distance from s_step to the first sample at 63 % of it
    (linear interpolation). None when there is no response."""
    s, Fy = np.asarray(s, float), np.asarray(Fy, float)
    after = s >= s_step
    if after.sum() < 5:
        return None
    sa, fa = s[after], Fy[after]
    base = float(np.mean(Fy[~after][-5:])) if (~after).any() else 0.0
    n0 = int(len(fa) * steady_from)
    steady = float(np.mean(fa[n0:])) - base
    if not abs(steady) > 1e-9:
        return None
    x = (fa - base) / steady
    j = int(np.argmax(x >= 0.63))
    if x[j] < 0.63:
        return None
    if j == 0:
        length = float(sa[0] - s_step)
    else:
        f = (0.63 - x[j - 1]) / (x[j] - x[j - 1])
        length = float(sa[j - 1] + f * (sa[j] - sa[j - 1]) - s_step)
    return {"steady": steady + base, "length": length}


# ---------------------------------------------------------------------------- bag
WHEEL_TOPIC = re.compile(r"^(?P<ns>.*)/wheels/(?P<wheel>[^/]+)/(?P<kind>wrench|contact_wrench|slip)$")


def load_outputs(bag) -> dict:
    """The node's outputs in a bag, per wheel: {wheel: {"t": header stamps [s] of the
    wrenches, "Fx".. "Mz", "frame": "W" (contact_wrench) or frame of the wrench,
    "slip": {field: array}, "recv_ns": bag times of the wrenches}}."""
    import msg_adapters as ma
    from pac2002_bridge.bags import bag_topics, read_bag
    topics = {t: WHEEL_TOPIC.match(t) for t in bag_topics(bag)}
    topics = {t: mm for t, mm in topics.items() if mm}
    kinds = {}
    for t, mm in topics.items():
        kinds.setdefault(mm["wheel"], set()).add(mm["kind"])
    wanted = [t for t, mm in topics.items() if mm["kind"] == "slip"
              or mm["kind"] == ("contact_wrench" if "contact_wrench" in kinds[mm["wheel"]]
                                else "wrench")]
    raw: dict[str, dict] = {}
    for topic, _, stamp, msg in read_bag(bag, wanted):
        mm = topics[topic]
        d = raw.setdefault(mm["wheel"], {"w": [], "s": [], "frame": ""})
        if mm["kind"] == "slip":
            d["s"].append((stamp, list(msg.data)))
        else:
            f, tq = msg.wrench.force, msg.wrench.torque
            d["w"].append((ma.stamp_to_ns(msg.header.stamp), stamp, f.x, f.y, f.z, tq.x, tq.y,
                           tq.z))
            d["frame"] = "W" if mm["kind"] == "contact_wrench" else msg.header.frame_id
    out = {}
    for wheel in sorted(raw, key=_wheel_order):
        d = raw[wheel]
        w = np.array(d["w"], float).reshape(-1, 8)
        r = {"t": w[:, 0] * 1e-9, "recv_ns": w[:, 1].astype(np.int64), "frame": d["frame"]}
        for j, k in enumerate(("Fx", "Fy", "Fz", "Mx", "My", "Mz")):
            r[k] = w[:, 2 + j]
        slip = np.array([v for _, v in d["s"]], float).reshape(len(d["s"]), -1)
        s_recv = np.array([st for st, _ in d["s"]], np.int64)
        if slip.size and slip.shape[1] == len(ma.SLIP_FIELDS):
            if len(slip) == len(w):
                ts = r["t"]
            else:           # some lost: place them by receive time on the wrenches' clock
                ts = (s_recv - (w[0, 1] if len(w) else s_recv[0])) * 1e-9 + (r["t"][0] if len(w) else 0.0)
            r["slip"] = {k: slip[:, j] for j, k in enumerate(ma.SLIP_FIELDS)}
            r["slip_t"] = ts
        out[wheel] = r
    return out


def _wheel_order(name):
    order = {"fl": 0, "fr": 1, "rl": 2, "rr": 3}
    return (order.get(name, 9), name)


def bag_plots(bag, out_dir=".", data: dict | None = None) -> list[Path]:
    """Time histories of an output bag as PNG files (forces.png, slips.png)."""
    plt = pyplot()
    data = data if data is not None else load_outputs(bag)
    if not data:
        raise PlotError(f"{bag}: no wheels/<name>/(contact_)wrench or slip topics to plot")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = min(float(d["t"][0]) for d in data.values() if len(d["t"]))
    files = []
    fig, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
    for wheel, d in data.items():
        for ax, k in zip(axes, ("Fx", "Fy", "Fz", "Mz")):
            ax.plot(d["t"] - t0, d[k], lw=1, label=wheel)
    frame = next(iter(data.values()))["frame"]
    where = "W-axis at the contact point" if frame == "W" else f"wheel centre, frame '{frame}'"
    for ax, k in zip(axes, ("Fx [N]", "Fy [N]", "Fz [N]", "Mz [Nm]")):
        ax.set_ylabel(k)
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis="y", useOffset=False, style="plain")
        _flat_limits(ax, [d[k.split()[0]] for d in data.values()])
    fz_max = max(float(np.max(d["Fz"])) if len(d["Fz"]) else 0.0 for d in data.values())
    axes[2].set_ylim(0.0, 1.15 * fz_max if fz_max > 0.0 else 1.0)
    axes[0].legend(fontsize=8, ncol=len(data), loc="best")
    axes[0].set_title(f"{Path(bag).name}: tire forces ({where})", fontsize=9)
    axes[-1].set_xlabel("time [s] (input header stamps)")
    files.append(_save(fig, out / "forces.png"))

    slips = {w: d for w, d in data.items() if "slip" in d}
    if slips:
        fig, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
        for wheel, d in slips.items():
            s, ts = d["slip"], d["slip_t"] - t0
            axes[0].plot(ts, s["kappa"], lw=1, label=wheel)
            axes[1].plot(ts, np.degrees(s["alpha"]), lw=1, label=wheel)
            axes[2].plot(ts, np.degrees(s["gamma"]), lw=1, label=wheel)
            axes[3].plot(ts, s["Vx"], lw=1, label=wheel)
        for ax, k, key in zip(axes, ("kappa [-]", "alpha [deg]", "gamma [deg]", "Vx [m/s]"),
                              ("kappa", "alpha", "gamma", "Vx")):
            ax.set_ylabel(k)
            ax.grid(True, alpha=0.3)
            _flat_limits(ax, [d["slip"][key] for d in slips.values()])
        axes[0].legend(fontsize=8, ncol=len(slips), loc="best")
        axes[0].set_title(f"{Path(bag).name}: slip quantities (wheels/<name>/slip)", fontsize=9)
        axes[-1].set_xlabel("time [s]")
        files.append(_save(fig, out / "slips.png"))
    return files


# ---------------------------------------------------------------------------- CLI
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="pac2002-plot", description="PNG plots of a tire's "
                                 "characteristic curves or of a recorded node run.")
    sub = ap.add_subparsers(dest="what", required=True)
    c = sub.add_parser("curves", help="characteristic curves of a .tir file")
    c.add_argument("tir", nargs="?", default=None, help="property file (default: shipped)")
    c.add_argument("--out", required=True, help="output directory")
    c.add_argument("--use-mode", type=int, default=4, help="steady-state USE_MODE (default 4)")
    c.add_argument("--no-time-domain", action="store_true",
                   help="skip the step response and parking plots (a few seconds)")
    b = sub.add_parser("bag", help="time histories of a bag of the node's outputs")
    b.add_argument("bag")
    b.add_argument("--out", required=True, help="output directory")
    args = ap.parse_args(argv)
    try:
        if args.what == "curves":
            files = curves(args.tir, args.out, args.use_mode, not args.no_time_domain)
        else:
            files = bag_plots(args.bag, args.out)
    except PlotError as e:
        print(f"pac2002-plot: {e}", file=sys.stderr)
        return 2
    except Exception as e:          # bad file: one line, not a traceback
        from pac2002_bridge.bags import BagError
        import pac2002_ros as pac
        if isinstance(e, (BagError, pac.TirError, pac.ParameterError, OSError, ValueError)):
            print(f"pac2002-plot: {e}", file=sys.stderr)
            return 1
        raise
    for f in files:
        print(f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
