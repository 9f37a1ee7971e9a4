#!/usr/bin/env python3
"""Regenerate tests/data/golden_report: the report's two maneuvers, inputs and outputs.

    .venv/bin/python scripts/make_golden_bag.py

front_left drives the pure lateral case, front_right the combined case (report section 4:
|V| 16.6 m/s, alpha = 15 deg sin(2 pi t / 8), kappa from -1 to 1 over 8 s for combined,
Fz 8000 N through the vertical deflection), as wheel states at 100 Hz; the outputs are what
`tire-bag replay` with config/car4.yaml computes from them with this version of the code.
A regression test (tests/test_bag.py) replays the inputs and compares with these outputs:
regenerate only when a change of the model's numbers is intended, and say so in the commit.
"""
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from tire_model.ros import bag_files  # noqa: E402
from tire_model import node_config, tire_properties, maneuvers  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "tests", "data", "golden_report")
MANEUVERS = {"front_left": (maneuvers.report_alpha, lambda t: 0.0),
             "front_right": (maneuvers.report_alpha, maneuvers.report_kappa)}


def main():
    cfg = node_config.from_yaml(tire_properties.shipped_file("car4.yaml"))
    params = tire_properties.load(tire_properties.shipped_file("default_car.tir"))
    with tempfile.TemporaryDirectory() as tmp:
        inputs = os.path.join(tmp, "inputs")
        bag_files.write_maneuver_inputs(inputs, MANEUVERS, params)
        shutil.rmtree(OUT, ignore_errors=True)
        res = bag_files.replay(inputs, cfg, OUT, with_inputs=True, progress=False)
    size = sum(os.path.getsize(os.path.join(OUT, f)) for f in os.listdir(OUT))
    print(f"wrote {OUT}: {res['inputs']} inputs, {res['outputs']} outputs, {size / 1024:.0f} kB")


if __name__ == "__main__":
    main()
