"""``tire-rig``: a launch-free tyre test rig with prescribed slips and load (report section 4).

    tire-rig MANEUVER --tir FILE --out DIR [--dt S] [--fz N] [--model transient|steady]
    tire-rig frequency --tir FILE --out DIR [--speeds 10,20,30] [--loads 4000,8000]
                       [--freqs 0.5,1,...] [--amplitude DEG] [--large-amplitude DEG]

The maneuvers (``lateral``, ``combined``, ``constant``, ``step_steer``, ``braking``,
``reversing``, ``standstill``) are defined and described in :mod:`tire_model.maneuvers`.

Writes ``DIR/MANEUVER.csv`` (columns ``t, alpha, kappa, fz, fx, fy, mz, mx, my, alpha_t,
kappa_t``: s, rad, -, N, N m; ISO-W contact frame as ``tire-eval``) for ``--model`` and PNG
figures (``DIR/MANEUVER_*.png``) with the transient and steady-state curves on one axes.
Camber is 0 as in the report. ``--fz`` defaults to the report's 8000 N.

``frequency`` (report section 4.1): slip-angle sines at 0.5-20 Hz for each speed and load,
free rolling; writes ``DIR/frequency.csv`` (columns of ``maneuvers.FREQ_COLUMNS``) and the
Bode figure ``DIR/frequency_bode.png``: gain and phase of Fy / alpha against the first-order
lag with tau = sigma_alpha / |V_x|, at a small amplitude (linear relaxation) and at a large
one (linear relaxation and the non-linear relaxation of eq. 25), each normalised by the
steady-state tyre at the same amplitude.
"""
from __future__ import annotations

import argparse
import csv
import os
import sys

import numpy as np

from .. import extras, tire_properties
from ..maneuvers import (COLUMNS, DEG, FREQ_COLUMNS, MANEUVERS, SWEEP_HZ, frequency_response,
                         run)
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


def _floats(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of numbers")
    if not values or not all(v > 0 for v in values):
        raise argparse.ArgumentTypeError(f"{text!r}: give positive numbers")
    return values


def plot_bode(sweeps: dict[str, dict[str, np.ndarray]], path: str, title: str) -> str:
    """Gain and phase of each sweep (model markers) against the first-order theory (lines)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    panels = [("small", ["small"]), ("large", ["large", "large_nl"])]
    names = {"small": "linear relaxation", "large": "linear relaxation",
             "large_nl": "non-linear relaxation (eq. 25)"}
    markers = {"small": "o", "large": "o", "large_nl": "^"}
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for col, (panel, keys) in enumerate(panels):
        amp = None
        for key in keys:
            d = sweeps[key]
            amp = float(d["amplitude"][0]) / DEG
            combos = sorted(set(zip(d["speed"], d["fz"])))
            for i, (v, fz) in enumerate(combos):
                sel = (d["speed"] == v) & (d["fz"] == fz)
                f = d["f"][sel]
                c = colours[i % len(colours)]
                label = f"{names[key]}, {v:g} m/s, {fz:g} N"
                axes[0, col].semilogx(f, d["gain"][sel], markers[key], color=c, ms=4,
                                      mfc="none" if key == "large_nl" else c, label=label)
                axes[1, col].semilogx(f, d["phase_deg"][sel], markers[key], color=c, ms=4,
                                      mfc="none" if key == "large_nl" else c)
                if key == keys[0]:
                    axes[0, col].semilogx(f, d["theory_gain"][sel], "-", color=c, lw=0.9)
                    axes[1, col].semilogx(f, d["theory_phase_deg"][sel], "-", color=c, lw=0.9)
        axes[0, col].set_title(f"amplitude {amp:g} deg (lines: 1 / (1 + j w sigma_alpha / V))",
                               fontsize=9)
        axes[0, col].set_ylabel("|Fy / alpha|, normalised [-]")
        axes[1, col].set_ylabel("phase of -Fy behind alpha [deg]")
        axes[1, col].set_xlabel("frequency [Hz]")
        axes[0, col].legend(fontsize=6.5)
        for ax in axes[:, col]:
            ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def frequency_main(args, params) -> int:
    small, large = args.amplitude * DEG, args.large_amplitude * DEG
    sweep = dict(speeds=args.speeds, loads=args.loads, freqs=args.freqs)
    sweeps = {"small": frequency_response(params, amplitude=small, **sweep),
              "large": frequency_response(params, amplitude=large, **sweep),
              "large_nl": frequency_response(params, amplitude=large, nonlinear=True, **sweep)}
    csv_path = os.path.join(args.out, "frequency.csv")
    with open(csv_path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(FREQ_COLUMNS)
        for d in sweeps.values():
            for i in range(len(d["f"])):
                w.writerow([repr(float(d[c][i])) for c in FREQ_COLUMNS])
    print(f"tire-rig: wrote {csv_path}", file=sys.stderr)
    d = sweeps["small"]
    upto = d["f"] <= 15.0
    gain_err = np.abs(d["gain"][upto] / d["theory_gain"][upto] - 1.0).max()
    phase_err = np.abs(d["phase_deg"][upto] - d["theory_phase_deg"][upto]).max()
    print(f"tire-rig: frequency ({args.amplitude:g} deg): up to 15 Hz the gain is within "
          f"{100 * gain_err:.3g} % and the phase within {phase_err:.3g} deg of the first-order "
          "lag sigma_alpha / |V_x|", file=sys.stderr)
    if not args.no_plot:
        title = (f"Fy / alpha frequency response, {os.path.basename(params.path)}, free "
                 "rolling, camber 0")
        path = plot_bode(sweeps, os.path.join(args.out, "frequency_bode.png"), title)
        print(f"tire-rig: wrote {path}", file=sys.stderr)
    return 0


@extras.cli("tire-rig")
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="tire-rig", description=__doc__.split("\n\n")[0],
                                 epilog="maneuvers: " + ", ".join(MANEUVERS))
    ap.add_argument("maneuver", choices=sorted(MANEUVERS) + ["frequency"])
    ap.add_argument("--tir", default="default_car.tir",
                    help=".tir file or the name of a shipped one (default: default_car.tir)")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--dt", type=float, default=0.01, help="step [s] (default 0.01)")
    ap.add_argument("--fz", type=float, default=8000.0, help="vertical load [N] (default 8000)")
    ap.add_argument("--model", choices=("transient", "steady"), default="transient",
                    help="model written to the CSV (the figures show both)")
    ap.add_argument("--no-plot", action="store_true", help="CSV only")
    ap.add_argument("--speeds", type=_floats, default=(10.0, 20.0, 30.0),
                    help="frequency: speeds [m/s] (default 10,20,30)")
    ap.add_argument("--loads", type=_floats, default=(4000.0, 8000.0),
                    help="frequency: loads [N] (default 4000,8000)")
    ap.add_argument("--freqs", type=_floats, default=SWEEP_HZ,
                    help="frequency: frequencies [Hz] (default 0.5 ... 20, 12 values)")
    ap.add_argument("--amplitude", type=float, default=0.1,
                    help="frequency: small slip-angle amplitude [deg] (default 0.1)")
    ap.add_argument("--large-amplitude", type=float, default=8.0,
                    help="frequency: large amplitude [deg] (default 8)")
    args = ap.parse_args(argv)
    if not args.no_plot:
        extras.require("tire-rig", "matplotlib", hint="or pass --no-plot for the CSV only")
    try:
        params = tire_properties.load(tire_properties.resolve(args.tir))
        os.makedirs(args.out, exist_ok=True)
        if args.maneuver == "frequency":
            if not (0.0 < args.amplitude < 45.0 and 0.0 < args.large_amplitude < 45.0):
                raise ValueError("--amplitude and --large-amplitude must be in (0, 45) deg")
            return frequency_main(args, params)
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
