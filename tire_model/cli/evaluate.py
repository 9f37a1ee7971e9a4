"""``tire-eval``: steady-state Magic Formula over a CSV of operating points.

    tire-eval --tir FILE --input IN.csv --output OUT.csv [--use-mode N] [--side left|right]

IN.csv has a header and the columns ``fz`` [N], ``kappa`` [-], ``alpha`` [rad], ``gamma``
[rad], ``vx`` [m/s], optionally ``omega`` [rad/s], ``pressure`` [Pa] (MF 6.x; default the
file's INFLPRES) and ``phit`` [1/m] (turn slip, MF 6.x with turn slip; default 0). OUT.csv repeats them and adds ``fx, fy,
mx, my, mz`` [N, N m]: ISO-W contact frame, forces of the road on the tyre, combined or not
as the file's USE_MODE says unless ``--use-mode`` overrides it. Limits are applied as MF-Tyre
applies them; the column ``flags`` says which (bits in ``tire_model.magic_formula.FLAGS``).
"""
from __future__ import annotations

import argparse
import csv
import sys

import numpy as np

from .. import extras, frames, magic_formula as mf, tire_properties
from ..tir_reader import TirError

INPUTS = ("fz", "kappa", "alpha", "gamma", "vx")
OPTIONAL = ("omega", "pressure", "phit")
OUTPUTS = ("fx", "fy", "mx", "my", "mz")


class CsvError(ValueError):
    """A bad input CSV: the message names the file, line and column."""


def read_inputs(path: str) -> dict[str, np.ndarray]:
    """Read the input columns of ``path``; raises :class:`CsvError`."""
    try:
        fh = open(path, newline="")
    except OSError as exc:
        raise CsvError(f"{path}: cannot open: {exc.strerror}") from None
    with fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip().lower() for h in next(reader)]
        except StopIteration:
            raise CsvError(f"{path}: empty file, expected a header with "
                           f"{', '.join(INPUTS)}") from None
        except (csv.Error, UnicodeDecodeError) as exc:
            raise CsvError(f"{path}:1: cannot read the header: {exc}") from None
        missing = [c for c in INPUTS if c not in header]
        if missing:
            raise CsvError(f"{path}:1: missing column(s) {', '.join(missing)}; the header is "
                           f"{','.join(header)!r}, expected {','.join(INPUTS)}[,omega]")
        wanted = list(INPUTS) + [c for c in OPTIONAL if c in header]
        idx = {c: header.index(c) for c in wanted}
        cols: dict[str, list[float]] = {c: [] for c in wanted}
        try:
            for row in reader:
                if not row or all(not f.strip() for f in row):
                    continue
                line = reader.line_num
                if len(row) != len(header):
                    raise CsvError(f"{path}:{line}: {len(row)} fields, the header has "
                                   f"{len(header)}")
                for c in wanted:
                    text = row[idx[c]].strip()
                    try:
                        value = float(text)
                    except ValueError:
                        raise CsvError(f"{path}:{line}: column {c}: {text!r} is not a "
                                       "number") from None
                    if not np.isfinite(value):
                        raise CsvError(f"{path}:{line}: column {c}: {text!r} is not finite")
                    cols[c].append(value)
        except (csv.Error, UnicodeDecodeError) as exc:
            raise CsvError(f"{path}:{reader.line_num}: {exc}") from None
    if not cols["fz"]:
        raise CsvError(f"{path}: no data rows")
    return {c: np.array(v) for c, v in cols.items()}


def run(tir: str, input_csv: str, output_csv: str, use_mode: int | None = None,
        side: str | None = None) -> int:
    params = tire_properties.load(tire_properties.resolve(tir))
    for w in params.warnings:
        print(f"tire-eval: warning: {w}", file=sys.stderr)
    sign = frames.tire_side_sign(params, side, use_mode)
    coeffs = mf.Coefficients(params, side=sign, use_mode=use_mode)
    cols = read_inputs(input_csv)
    if "pressure" in cols and not coeffs.MF6:
        print(f"tire-eval: warning: {params.path} is {params.format}: it has no pressure "
              "terms, the pressure column is ignored", file=sys.stderr)
    if "pressure" in cols and np.any(cols["pressure"] <= 0):
        raise CsvError(f"{input_csv}: column pressure: values must be positive [Pa]")
    if "phit" in cols and np.any(cols["phit"] != 0.0) and not coeffs.TURN_SLIP:
        raise CsvError(f"{input_csv}: column phit: turn slip needs an MF 6.x file with turn-"
                       "slip coefficients and --use-mode 5 (or a file USE_MODE ending in 5)")
    res = mf.evaluate_array(coeffs, cols["fz"], cols["kappa"], cols["alpha"], cols["gamma"],
                            cols["vx"], cols.get("omega"), pressure=cols.get("pressure"),
                            phit=cols.get("phit"))
    names = list(cols) + list(OUTPUTS) + ["flags"]
    data = [cols[c] for c in cols] + [getattr(res, c) for c in OUTPUTS]
    with open(output_csv, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for i in range(len(cols["fz"])):
            w.writerow([repr(float(d[i])) for d in data] + [int(res.flags[i])])
    return len(cols["fz"])


@extras.cli("tire-eval")
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="tire-eval", description=__doc__.split("\n\n")[0])
    ap.add_argument("--tir", required=True, help=".tir file, or the name of a shipped one")
    ap.add_argument("--input", required=True,
                    help="CSV with fz,kappa,alpha,gamma,vx[,omega][,pressure][,phit]")
    ap.add_argument("--output", required=True, help="CSV to write")
    ap.add_argument("--use-mode", type=int, default=None,
                    help="override the file's USE_MODE (3 uncombined, 4 combined, 5 combined "
                         "with turn slip, ...)")
    ap.add_argument("--side", choices=frames.SIDES, default=None,
                    help="side the tyre is mounted on (default: as in the file)")
    args = ap.parse_args(argv)
    try:
        n = run(args.tir, args.input, args.output, args.use_mode, args.side)
    except (TirError, CsvError, ValueError) as exc:
        print(f"tire-eval: error: {exc}", file=sys.stderr)
        return 2
    print(f"tire-eval: {n} points -> {args.output}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
