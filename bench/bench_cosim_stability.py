#!/usr/bin/env python3
"""Closed-loop stability of an explicit client with the tyres: step size, input hold, and the
standstill after a hard stop (examples/vehicle_cosim.py's 1500 kg car, in process through the
node's message path: the same numbers as over ROS 2).

    .venv/bin/python bench/bench_cosim_stability.py [--dts 1 2 3 4 5] [--damping 770 3000]

Each run brakes the car from 5 m/s to a stop with the wheels held by the brakes, then lets it
rock on its tyres for 3 s; the node's substep equals the client's step. Printed per run: the
rocking frequency [Hz] and decay rate [1/s] of the forward speed after the stop (zero
crossings and successive peaks), the damping ratio, and whether the loop blew up (a tyre
reset or a speed oscillation that grows).
"""
from __future__ import annotations

import argparse
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "examples"))     # the example, as a user copies it
import vehicle_cosim as vc  # noqa: E402

from tire_model.node_config import NodeConfig  # noqa: E402

SIDES = {"front_left": "left", "front_right": "right", "rear_left": "left",
         "rear_right": "right"}


def rocking(t, u, t_from):
    """(frequency [Hz], decay rate [1/s], peak-to-peak of the first cycle [m/s]) of u(t)
    after t_from."""
    pts = [(a, b) for a, b in zip(t, u) if a >= t_from]
    crossings = [pts[i][0] for i in range(1, len(pts))
                 if (pts[i - 1][1] < 0.0) != (pts[i][1] < 0.0)]
    peaks = []
    for i in range(1, len(pts) - 1):
        if abs(pts[i][1]) >= abs(pts[i - 1][1]) and abs(pts[i][1]) > abs(pts[i + 1][1]):
            peaks.append((pts[i][0], abs(pts[i][1])))
    if len(crossings) < 3 or len(peaks) < 4:
        return math.nan, math.nan, math.nan
    freq = (len(crossings) - 1) / 2 / (crossings[-1] - crossings[0])
    (t0, a0), (t1, a1) = peaks[1], peaks[-2]
    decay = math.log(a0 / a1) / (t1 - t0) if a1 > 0 else math.inf
    return freq, decay, 2 * peaks[0][1]


def run(dt, hold, damping, duration=4.0):
    cfg = NodeConfig.from_values({"wheels": vc.WHEELS, "mode": "lockstep", "substep_s": dt,
                                  "input_hold": hold, "low_speed_damping": damping},
                                 {w: {"side": SIDES[w]} for w in vc.WHEELS})
    tires = vc.InProcessTires(cfg)
    car = vc.Car()
    veh = vc.make_vehicle(car, cfg, 5.0)
    log = vc.simulate(tires, veh, dt, duration, lambda t: vc.Controls(brake=1.0))
    resets = sum(ch.model_resets for ch in tires.path.grid.wheels.values())
    stopped = next((a for a, s in zip(log["t"], veh.spin.values()) if False), None)
    # the stop: the first time the forward speed crosses zero
    t_stop = next((a for a, b in zip(log["t"], log["speed"]) if b <= 0.0), math.nan)
    f, d, pp = rocking(log["t"], log["speed"], t_stop + 0.05) if t_stop == t_stop else \
        (math.nan,) * 3
    tail = max(abs(b) for a, b in zip(log["t"], log["speed"]) if a > duration - 0.5)
    blew_up = bool(resets) or not math.isfinite(tail) or tail > 0.5 or d < 0
    del stopped
    return f, d, pp, blew_up, t_stop


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dts", type=float, nargs="+", default=[1, 2, 3, 4, 5], help="[ms]")
    ap.add_argument("--holds", nargs="+", default=["first_order", "zero_order"])
    ap.add_argument("--damping", type=float, nargs="+", default=[770.0])
    args = ap.parse_args(argv)
    m = vc.Car().mass
    print(f"explicit-Euler client, {m:g} kg car braked from 5 m/s to a stop, then 3 s on its "
          "tyres (brakes held)")
    print(f"{'step':>6} {'hold':>12} {'D_low':>7} {'freq':>7} {'decay':>7} {'zeta':>6} "
          f"{'first p-p':>9}  result")
    for damping in args.damping:
        for hold in args.holds:
            for dt_ms in args.dts:
                f, d, pp, bad, t_stop = run(dt_ms * 1e-3, hold, damping)
                zeta = d / math.hypot(2 * math.pi * f, d) if f == f else math.nan
                print(f"{dt_ms:4g}ms {hold:>12} {damping:7g} {f:6.2f}Hz {d:6.2f}/s "
                      f"{zeta:6.3f} {pp:7.3f}m/s  {'UNSTABLE' if bad else 'stable'}",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
