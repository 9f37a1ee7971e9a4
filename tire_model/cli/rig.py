"""``tire-rig``: a launch-free tyre test rig with prescribed slips and load (report section 4).

    tire-rig MANEUVER --tir FILE --out DIR [--dt S] [--fz N] [--model transient|steady]

Maneuvers (t in s):

- ``lateral``: the report's pure lateral case, |V| = 16.6 m/s, alpha = 15 deg sin(2 pi t / 8),
  kappa = 0, 8 s;
- ``combined``: the same alpha with kappa from -1 to 1 linearly over 8 s;
- ``constant``: alpha = 5 deg, kappa = 0.05, 4 s;
- ``step_steer``: alpha steps from 0 to 5 deg at t = 0.5 s, 2 s;
- ``braking``: from 16.6 m/s at 6 m/s^2 to a stop with kappa = -0.1 while rolling, alpha 2 deg,
  then 2 s at standstill;
- ``reversing``: free rolling from +2 m/s to -2 m/s over 4 s at alpha 2 deg;
- ``standstill``: 60 s at zero speed and spin with seeded noise on the velocities.

Writes ``DIR/MANEUVER.csv`` (columns ``t, alpha, kappa, fz, fx, fy, mz, mx, my, alpha_t,
kappa_t``: s, rad, -, N, N m; ISO-W contact frame as ``tire-eval``) for ``--model`` and PNG
figures (``DIR/MANEUVER_*.png``) with the transient and steady-state curves on one axes.
Camber is 0 as in the report. ``--fz`` defaults to the report's 8000 N.
"""
from __future__ import annotations

import argparse
import csv
import os
import sys

import numpy as np

from .. import extras, tire_properties
from ..maneuvers import COLUMNS, MANEUVERS, run
from ..tir_reader import TirError


def write_csv(path: str, data: dict[str, np.ndarray]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for i in range(len(data["t"])):
            w.writerow([repr(float(data[c][i])) for c in COLUMNS])


# x, y, label, report figure
FIGURES = {
    "lateral": [("alpha", "fy", "fig3_fy_alpha"), ("alpha", "mz", "fig4_mz_alpha")],
    "combined": [("kappa", "fx", "fig5_fx_kappa"), ("alpha", "fy", "fig6_fy_alpha"),
                 ("alpha", "mz", "fig7_mz_alpha"), ("fx", "fy", "fig10_fx_fy"),
                 ("fx", "mz", "fig11_fx_mz")],
}
LABELS = {"alpha": "slip angle alpha [deg]", "kappa": "longitudinal slip kappa [-]",
          "fx": "Fx [N]", "fy": "Fy [N]", "mz": "Mz [N m]", "t": "t [s]"}


def plot(maneuver: str, runs: dict[str, dict[str, np.ndarray]], out_dir: str,
         title: str) -> list[str]:
    """PNG figures comparing the models of ``runs`` ({'transient': data, 'steady': data})."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    specs = FIGURES.get(maneuver, [("t", "fx", "fx_t"), ("t", "fy", "fy_t"),
                                   ("t", "mz", "mz_t")])
    paths = []
    for x, y, name in specs:
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        for model, data in runs.items():
            xs = np.degrees(data[x]) if x == "alpha" else data[x]
            ax.plot(xs, data[y], label=f"{model} ({'transient slips' if model == 'transient' else 'kinematic slips'})",
                    lw=1.4 if model == "transient" else 1.0,
                    ls="-" if model == "transient" else "--")
        ax.set_xlabel(LABELS[x])
        ax.set_ylabel(LABELS[y])
        ax.set_title(f"{maneuver}: {LABELS[y].split()[0]} vs {LABELS[x].split()[0]}\n{title}",
                     fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = os.path.join(out_dir, f"{maneuver}_{name}.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


@extras.cli("tire-rig")
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="tire-rig", description=__doc__.split("\n\n")[0],
                                 epilog="maneuvers: " + ", ".join(MANEUVERS))
    ap.add_argument("maneuver", choices=sorted(MANEUVERS))
    ap.add_argument("--tir", default="default_car.tir",
                    help=".tir file or the name of a shipped one (default: default_car.tir)")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--dt", type=float, default=0.01, help="step [s] (default 0.01)")
    ap.add_argument("--fz", type=float, default=8000.0, help="vertical load [N] (default 8000)")
    ap.add_argument("--model", choices=("transient", "steady"), default="transient",
                    help="model written to the CSV (the figures show both)")
    ap.add_argument("--no-plot", action="store_true", help="CSV only")
    args = ap.parse_args(argv)
    if not args.no_plot:
        extras.require("tire-rig", "matplotlib", hint="or pass --no-plot for the CSV only")
    try:
        params = tire_properties.load(tire_properties.resolve(args.tir))
        os.makedirs(args.out, exist_ok=True)
        runs = {m: run(args.maneuver, params, args.dt, args.fz, m, progress=True)
                for m in ("transient", "steady")}
    except (TirError, ValueError, OSError) as exc:
        print(f"tire-rig: error: {exc}", file=sys.stderr)
        return 2
    csv_path = os.path.join(args.out, f"{args.maneuver}.csv")
    write_csv(csv_path, runs[args.model])
    print(f"tire-rig: wrote {csv_path}", file=sys.stderr)
    if not args.no_plot:
        title = f"{os.path.basename(params.path)}, Fz {args.fz:g} N, dt {args.dt:g} s"
        for path in plot(args.maneuver, runs, args.out, title):
            print(f"tire-rig: wrote {path}", file=sys.stderr)
    d = runs[args.model]
    print(f"tire-rig: {args.maneuver} ({args.model}): peak |Fx| {np.abs(d['fx']).max():.1f} N, "
          f"peak |Fy| {np.abs(d['fy']).max():.1f} N, peak |Mz| {np.abs(d['mz']).max():.2f} N m",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
