"""Quality checks (pac2002_ros.checks) and the pac2002-check command."""
import re

import pytest

import pac2002_ros as pac
from pac2002_ros.checks import Finding, run_checks
from pac2002_ros.cli.check_cli import main

from oracle.tirfiles import tir_files, tir_path

SEED = tir_path("seed_235_60R16.tir")
FEDA = tir_path("chrono_feda_335_65R22_5_G275MSA_60psi.tir")


def edited_copy(tmp_path, src, **values):
    """A copy of `src` with KEY = value lines replaced (the key must exist once)."""
    text = src.read_text(encoding="latin-1")
    for key, value in values.items():
        text, n = re.subn(rf"(?im)^(\s*{key}\s*=\s*)\S+", rf"\g<1>{value}", text)
        assert n == 1, key
    out = tmp_path / f"edited_{src.name}"
    out.write_text(text, encoding="latin-1")
    return out


def levels(findings, level):
    return [f for f in findings if f.level == level]


@pytest.mark.parametrize("path", tir_files(), ids=lambda p: p.name)
def test_every_file_checks_without_exception(path):
    findings = run_checks(pac.load_tire(path))
    assert findings and all(isinstance(f, Finding) for f in findings)
    assert all(f.level in ("error", "warning", "info") and f.key and f.message for f in findings)
    assert not [f for f in findings if f.key == "scan" and f.level == "error"]
    keys = {f.key for f in findings}
    assert {"peak mux", "peak muy", "stiffness", "relaxation", "scan"} <= keys


def test_seed_has_no_errors():
    findings = run_checks(pac.load_tire(SEED))
    assert levels(findings, "error") == []
    camber = [f for f in findings if f.key == "camber"]
    assert camber and camber[0].level == "info" and "-213" in camber[0].message


def test_positive_pky1_is_a_ky_error(tmp_path):
    tp = pac.load_tire(edited_copy(tmp_path, SEED, PKY1="21.92"))
    errors = levels(run_checks(tp), "error")
    assert any(f.key == "PKY1" and "Ky" in f.message for f in errors)


def test_sae_camber_coefficients_are_an_error(tmp_path):
    tp = pac.load_tire(SEED)
    path = edited_copy(tmp_path, SEED, PVY3=repr(-tp.p["PVY3"]), PHY3=repr(-tp.p["PHY3"]))
    errors = levels(run_checks(pac.load_tire(path)), "error")
    assert [f.key for f in errors] == ["PVY3/PHY3"]
    assert "SAE" in errors[0].message


def test_pdx2_positive_warns(tmp_path):
    tp = pac.load_tire(edited_copy(tmp_path, SEED, PDX2="0.16395"))
    warnings = levels(run_checks(tp), "warning")
    assert any(f.key == "PDX1/PDX2" for f in warnings)


@pytest.mark.skipif(FEDA is None, reason="shared feda file not available")
def test_feda_kpumax_warning():
    findings = run_checks(pac.load_tire(FEDA))
    kpumax = [f for f in findings if f.key == "KPUMAX"]
    assert len(kpumax) == 1 and kpumax[0].level == "warning"
    assert "traction" in kpumax[0].message
    assert any(f.key == "FITTYP" and f.level == "warning" for f in findings)      # (111)
    assert any("friction ellipse used" in f.message and f.level == "info" for f in findings)


def test_cli_exit_codes(tmp_path, capsys):
    assert main([str(SEED)]) == 0
    out = capsys.readouterr().out
    assert str(SEED) in out and "USE_MODE 14" in out and "cosine weighting" in out
    sae = edited_copy(tmp_path, SEED, PVY3="0.32931", PHY3="-0.031415")
    assert main([str(SEED), str(sae)]) == 1
    assert "errors (1):" in capsys.readouterr().out
    broken = tmp_path / "broken.tir"
    broken.write_text("[MODEL]\nUSE_MODE = 4\nPKY1 = = 3\n")
    assert main([str(SEED), str(broken), str(sae)]) == 2        # unreadable wins
    cap = capsys.readouterr()
    assert "broken.tir" in cap.err and cap.out.count("== ") == 3
    assert main([str(tmp_path / "missing.tir")]) == 2
