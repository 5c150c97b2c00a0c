"""Where the tests find their .tir files.

The shared test data lives in ../shared/tir beside the repository (CI lays shared/ there;
on the developers' machines that is /work/shared/tir; override with PAC2002_TIR_DIR).  On a
machine without it (a clean CI clone) the two seed files shipped in config/ are used:
they are byte-identical copies of seed_235_60R16.tir and seed_205_55R16_belt.tir.
"""
import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SHARED_DIR = Path(os.environ.get("PAC2002_TIR_DIR", REPO.parent / "shared" / "tir"))

# shared name -> copy shipped in the repository
_SHIPPED = {
    "seed_235_60R16.tir": REPO / "config" / "pac2002_235_60R16.tir",
    "seed_205_55R16_belt.tir": REPO / "config" / "pac2002_205_55R16_belt.tir",
}


def tir_files():
    """All shared .tir files (sorted), else the shipped copies of the seed files."""
    files = sorted(SHARED_DIR.glob("*.tir")) if SHARED_DIR.is_dir() else []
    if not files:
        files = [p for p in _SHIPPED.values() if p.is_file()]
    return files


def tir_path(name):
    """Path of one shared file by name; the shipped copy if the shared one is absent;
    None if neither exists."""
    shared = SHARED_DIR / name
    if shared.is_file():
        return shared
    shipped = _SHIPPED.get(name)
    if shipped is not None and shipped.is_file():
        return shipped
    return None
