#!/usr/bin/env python3
"""Cost of one tyre step: kinematics + transient states + Magic Formula.

    .venv/bin/python bench/bench_tire_step.py

Prints the median microseconds of one Tire.step from a wheel pose and twist (what the node
does per wheel and substep), split into kinematics and the rest, for the transient and the
steady-state model. Noisy machine: read the ratios.
"""
import math
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from tire_model import kinematics as K, tire_properties  # noqa: E402
from tire_model.transient import Tire  # noqa: E402


def median_us(fn, n=5000, repeat=7):
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for i in range(n):
            fn(i)
        runs.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(runs)


def main():
    p = tire_properties.load(tire_properties.shipped_file("default_car.tir"))
    R = np.eye(3)
    states = [([0.0, 0.0, 0.30], R, [15.0, 0.3 * math.sin(i / 50), 0.0],
               [0.0, 15.0 / 0.305 * (1 + 0.05 * math.sin(i / 30)), 0.1]) for i in range(500)]
    kin = median_us(lambda i: K.contact_from_wheel(*states[i % 500], 0.3165))
    contacts = [K.contact_from_wheel(*s, 0.3165) for s in states]
    for model in ("transient", "steady"):
        tire = Tire(p, model=model)
        step = median_us(lambda i: tire.step(0.001, contacts[i % 500]))
        print(f"{model:9s}: kinematics {kin:.1f} us + tire step {step:.1f} us = "
              f"{kin + step:.1f} us per wheel and step")


if __name__ == "__main__":
    main()
