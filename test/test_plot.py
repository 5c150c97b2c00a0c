"""pac2002-plot: PNG files written (skipped only without matplotlib); the step-response fit."""
import math
import sys

import numpy as np
import pytest

import msg_adapters as ma
import pac2002_ros as pac
import pac2002_ros.manoeuvres as mv
from pac2002_bridge import plot
from pac2002_bridge.bags import write_bag
from pac2002_ros.tire import Tire

PNG = b"\x89PNG\r\n\x1a\n"


def is_png(path):
    return path.is_file() and path.stat().st_size > 5000 and path.read_bytes()[:8] == PNG


def test_relaxation_length_of_an_exponential():
    s = np.linspace(-1.0, 5.0, 601)
    sigma = 0.6
    Fy = np.where(s < 0, 10.0, 10.0 - 500.0 * (1.0 - np.exp(-np.maximum(s, 0) / sigma)))
    fit = plot.relaxation_length(s, Fy, 0.0)
    # 63 % of the step (not 1 - 1/e = 63.2 %): -sigma ln(0.37)
    assert fit["length"] == pytest.approx(-sigma * math.log(0.37), rel=3e-3)
    assert fit["steady"] == pytest.approx(10.0 - 500.0, rel=1e-3)
    assert plot.relaxation_length(s, np.zeros_like(s), 0.0) is None


def test_missing_matplotlib_is_a_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(plot.PlotError, match="pip install matplotlib"):
        plot.pyplot()


def test_curves_written(tmp_path):
    pytest.importorskip("matplotlib")
    files = plot.curves(None, tmp_path)
    names = {f.name for f in files}
    assert names == {"fx_kappa.png", "fy_alpha.png", "mz_alpha.png", "combined.png",
                     "step_response.png", "parking.png"}
    assert all(is_png(f) for f in files)


def output_bag(path, wheels=("fl", "fr")):
    """A bag of node-like outputs: a Tire driven by the rig, published as the node does."""
    m = mv.step_steer(rate=200.0, duration=0.6, wheels=list(wheels))
    tire = Tire(pac.default_tir_path(), sides=m.sides)
    recs = []
    for k in range(len(m)):
        out = tire.step(m.wheel_input(k), m.dt(k))
        st = int(m.stamp_ns[k])
        for i, w in enumerate(m.wheels):
            recs.append((f"/wheels/{w}/wrench", ma.wrench_stamped(
                st, "odom", out.force[i], out.torque[i]).msg, st + 1000))
            recs.append((f"/wheels/{w}/contact_wrench", ma.contact_wrench_stamped(
                st, f"{w}_contact", *(float(getattr(out, f)[i])
                                      for f in ("Fx", "Fy", "Fz", "Mx", "My", "Mz"))).msg, st + 1000))
            slip = {f: float(getattr(out, f)[i]) for f in ma.SLIP_FIELDS if f != "in_contact"}
            slip["in_contact"] = 1.0
            recs.append((f"/wheels/{w}/slip", ma.slip_state_array(slip).msg, st + 2000))
    write_bag(path, recs)
    return m


def test_bag_time_histories(tmp_path):
    pytest.importorskip("matplotlib")
    m = output_bag(tmp_path / "out_bag")
    data = plot.load_outputs(tmp_path / "out_bag")
    assert list(data) == ["fl", "fr"]
    d = data["fl"]
    assert d["frame"] == "W" and len(d["t"]) == len(m)
    np.testing.assert_allclose(d["t"], m.t, atol=1e-12)
    np.testing.assert_allclose(d["slip"]["alpha"], m.alpha[:, 0], atol=1e-12)
    assert np.all(d["Fz"] > 4000.0)
    files = plot.bag_plots(tmp_path / "out_bag", tmp_path / "png")
    assert [f.name for f in files] == ["forces.png", "slips.png"]
    assert all(is_png(f) for f in files)
    assert plot.main(["bag", str(tmp_path / "out_bag"), "--out", str(tmp_path / "png2")]) == 0
    assert is_png(tmp_path / "png2" / "forces.png")
    assert plot.main(["bag", str(tmp_path / "missing"), "--out", str(tmp_path / "x")]) == 1
