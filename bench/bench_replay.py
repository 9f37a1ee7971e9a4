#!/usr/bin/env python3
"""Offline replay speed: 4 wheels of 1 kHz wheel-state data through tire-bag replay.

    .venv/bin/python bench/bench_replay.py [--seconds 10] [--rate 1000]

Writes a bag of 4 wheels x --rate Hz x --seconds of the report's combined maneuver, replays
it with the node's model at rate_hz = --rate and 1 ms substeps, and prints the multiple of
real time, split into reading, modelling and writing.
"""
import dataclasses
import argparse
import cProfile
import io
import os
import pstats
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from tire_model.ros import bag_files  # noqa: E402
from tire_model import node_config, tire_properties, maneuvers  # noqa: E402



def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=1000.0)
    ap.add_argument("--profile", action="store_true", help="print where the time goes")
    args = ap.parse_args()
    cfg = node_config.from_yaml(tire_properties.shipped_file("car4.yaml"))
    cfg = dataclasses.replace(cfg, rate_hz=args.rate, substep_s=0.001)
    params = tire_properties.load(tire_properties.shipped_file("default_car.tir"))
    man = (maneuvers.report_alpha, maneuvers.report_kappa)
    with tempfile.TemporaryDirectory() as tmp:
        inp = os.path.join(tmp, "in")
        n = bag_files.write_maneuver_inputs(inp, {w: man for w in node_config.DEFAULT_WHEELS}, params,
                                         rate_hz=args.rate, duration=args.seconds)
        prof = cProfile.Profile() if args.profile else None
        t0 = time.perf_counter()
        if prof:
            prof.enable()
        res = bag_files.replay(inp, cfg, os.path.join(tmp, "out"), progress=False)
        if prof:
            prof.disable()
        wall = time.perf_counter() - t0
    print(f"replay: {n} wheel states (4 wheels x {args.rate:g} Hz x {args.seconds:g} s), "
          f"{res['outputs']} outputs: {wall:.2f} s for {res['bag_seconds']:.2f} s of data = "
          f"{res['bag_seconds'] / wall:.1f}x real time (target 200x)")
    print(f"  per wheel-substep: {wall / (4 * res['bag_seconds'] / 0.001) * 1e6:.1f} us "
          "(read + model + write)")
    if prof:
        s = io.StringIO()
        pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(12)
        print(s.getvalue())


if __name__ == "__main__":
    main()
