"""pac2002-eval: evaluate a tire property file on the rows of a CSV file.

    pac2002-eval TIRFILE --input IN.csv [--output OUT.csv] [--use-mode N] [--side left|right]

IN.csv has a header naming the columns Fz [N], kappa [-], alpha [rad], gamma [rad], Vx [m/s]
in any order, optionally phi [1/m] and pressure [Pa]; other columns are copied through.
OUT.csv (stdout for `-` or when omitted) holds the input columns, verbatim, followed by
Fx, Fy, Mx, My, Mz (ISO W-axis, N and Nm) printed with 17 significant digits, so every value
reads back as the same double. All rows are evaluated in one vectorised call.

Exit status: 0 ok, 2 unusable input (bad CSV or property file; one line on stderr).
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
from contextlib import nullcontext

import numpy as np

from .. import ParameterError, TirError, load_tire, steady_state

PROG = "pac2002-eval"
REQUIRED = ("Fz", "kappa", "alpha", "gamma", "Vx")
OPTIONAL = ("phi", "pressure")
STEADY_OUTPUTS = ("Fx", "Fy", "Mx", "My", "Mz")
TIME_COLUMN = "t"
NO_TRANSIENT = "time-series input needs the transient model (not available in this version)"


class InputError(Exception):
    """Unusable input; str() is the one-line message for stderr."""


def run_steady(tp, columns: dict) -> dict:
    """Steady-state outputs for numeric input columns (1-D float arrays of equal length).

    `columns` holds REQUIRED and any of OPTIONAL. Returns the STEADY_OUTPUTS arrays, in that
    order, plus "n_clipped" (int): evaluations clipped to a validity range.
    """
    r = steady_state(tp, columns["Fz"], columns["kappa"], columns["alpha"],
                     gamma=columns["gamma"], Vx=columns["Vx"],
                     phi=columns.get("phi", 0.0), pressure=columns.get("pressure"))
    out = {name: np.asarray(getattr(r, name), dtype=float) for name in STEADY_OUTPUTS}
    out["n_clipped"] = r.n_clipped
    return out


def read_csv(path: str, stream=None):
    """Header, text rows and numeric model columns of the input; raises InputError.

    `stream`: an open text stream to read instead of opening `path` (not closed here).
    """
    try:
        f = open(path, newline="", encoding="utf-8-sig") if stream is None else nullcontext(stream)
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror or e}") from None
    with f as text:
        reader = csv.reader(text)
        try:
            header = next(reader, None)
            if header is None:
                raise InputError(f"{path}: empty file (expected a header line)")
            header = [h.strip() for h in header]
            _check_header(path, reader.line_num, header)
            rows, where = [], []
            for row in reader:
                if not row or all(not c.strip() for c in row):   # blank line
                    continue
                here = f"row {len(rows) + 1} (line {reader.line_num})"
                if len(row) != len(header):
                    raise InputError(_ragged(path, here, row, header))
                rows.append(row)
                where.append(here)
        except csv.Error as e:
            raise InputError(f"{path}: line {reader.line_num}: malformed CSV: {e}") from None
        except UnicodeDecodeError as e:
            raise InputError(f"{path}: not UTF-8 text: {e.reason}") from None
    numeric = {name: _column(path, header.index(name), name, rows, where)
               for name in REQUIRED + OPTIONAL if name in header}
    return header, rows, numeric


def _check_header(path, line, header):
    where = f"{path}: line {line} (header)"
    if not any(header):
        raise InputError(f"{where}: empty header line")
    for i, name in enumerate(header):
        if not name:
            raise InputError(f"{where}: column {i + 1} has no name")
        if header.index(name) != i:
            raise InputError(f"{where}: column '{name}' appears twice")
    if TIME_COLUMN in header:
        raise InputError(f"{path}: column '{TIME_COLUMN}': {NO_TRANSIENT}")
    for name in REQUIRED:
        if name not in header:
            near = [h for h in header if h.lower() == name.lower()]
            hint = f" (found '{near[0]}'; names are case-sensitive)" if near else ""
            raise InputError(f"{where}: missing column '{name}'{hint}; "
                             f"required: {','.join(REQUIRED)}")
    for name in STEADY_OUTPUTS:
        if name in header:
            raise InputError(f"{where}: column '{name}' is an output column; rename it")


def _ragged(path, here, row, header):
    n, m = len(row), len(header)
    if n < m:
        return f"{path}: {here}: {n} fields, header has {m} (column '{header[n]}' missing)"
    return (f"{path}: {here}: {n} fields, header has {m} "
            f"(extra field after column '{header[-1]}')")


def _column(path, j, name, rows, where):
    values = np.empty(len(rows))
    for i, (row, here) in enumerate(zip(rows, where)):
        text = row[j].strip()
        try:
            v = float(text)
        except ValueError:
            what = "empty value" if not text else f"{text!r} is not a number"
            raise InputError(f"{path}: {here}, column '{name}': {what}") from None
        if not math.isfinite(v):
            raise InputError(f"{path}: {here}, column '{name}': {text!r} is not finite")
        if name == "pressure" and v <= 0.0:
            raise InputError(f"{path}: {here}, column '{name}': pressure must be > 0 Pa")
        values[i] = v
    return values


def write_csv(stream, header, rows, outputs: dict):
    """Input columns verbatim, then the output arrays with %.17g."""
    w = csv.writer(stream, lineterminator="\n")
    names = list(outputs)
    w.writerow(header + names)
    arrays = [outputs[n] for n in names]
    for i, row in enumerate(rows):
        w.writerow(row + ["%.17g" % a[i] for a in arrays])


def parse_args(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("tirfile", help="tire property file (.tir)")
    ap.add_argument("--input", "-i", required=True, help="input CSV (see module help)")
    ap.add_argument("--output", "-o", default="-", help="output CSV, '-' for stdout (default)")
    ap.add_argument("--use-mode", type=int, default=None,
                    help="override the file's USE_MODE (negative mirrors)")
    ap.add_argument("--side", choices=("left", "right"), default="left",
                    help="vehicle side the tire is mounted on (default left)")
    return ap.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        tp = load_tire(args.tirfile, side=args.side, use_mode=args.use_mode)
    except (TirError, ParameterError) as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 2
    try:
        header, rows, numeric = read_csv(args.input, sys.stdin if args.input == "-" else None)
        outputs = run_steady(tp, numeric)
    except (InputError, ValueError) as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 2
    n_clipped = outputs.pop("n_clipped")
    if n_clipped:
        print(f"{PROG}: {n_clipped} of {len(rows)} evaluations clipped to the validity "
              "ranges of the property file", file=sys.stderr)
    try:
        if args.output == "-":
            write_csv(sys.stdout, header, rows, outputs)
        else:
            with open(args.output, "w", newline="", encoding="utf-8") as f:
                write_csv(f, header, rows, outputs)
    except OSError as e:
        print(f"{PROG}: {args.output}: cannot write: {e.strerror or e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
