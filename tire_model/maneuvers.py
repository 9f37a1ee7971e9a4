"""Test-rig maneuvers with prescribed slips and load (report section 4), run on one tyre.

The command ``tire-rig`` (:mod:`tire_model.cli.rig`) writes them as CSV and figures.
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
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time

import numpy as np

from . import magic_formula as mf, tire_properties
from .kinematics import ContactState, contact_from_slips
from .tir_reader import TirError
from .transient import Tire

COLUMNS = ("t", "alpha", "kappa", "fz", "fx", "fy", "mz", "mx", "my", "alpha_t", "kappa_t")
V_REPORT = 16.6                      # m/s, report section 4
DEG = math.pi / 180.0


def report_alpha(t: float, period: float = 8.0) -> float:
    """The report's slip angle [rad]: 15 deg sin(2 pi t / 8 s) (section 4)."""
    return 15 * DEG * math.sin(2 * math.pi * t / period)


def report_kappa(t: float, duration: float = 8.0) -> float:
    """The report's combined-case slip ratio: -1 to 1 linearly over 8 s (section 4.2)."""
    return -1.0 + 2.0 * t / duration


def _slips(alpha, kappa, v=V_REPORT, duration=8.0):
    """A maneuver given as kinematic slips over time at constant |V|."""
    return duration, lambda t, re, fz: contact_from_slips(v, kappa(t), alpha(t), 0.0, fz, re)


def _braking():
    v0, decel, hold = V_REPORT, 6.0, 2.0
    t_stop = v0 / decel

    def at(t, re, fz):
        v = max(v0 - decel * t, 0.0)
        vx, vy = v * math.cos(2 * DEG), v * math.sin(2 * DEG)
        # kappa = -0.1 while rolling; the wheel stops with the vehicle
        return ContactState(vx=vx, vy=vy, omega=0.9 * vx / re, gamma=0.0, yaw_rate=0.0,
                            fz=fz)
    return t_stop + hold, at


def _reversing():
    def at(t, re, fz):
        v = 2.0 - t            # +2 -> -2 m/s over 4 s
        vx, vy = v * math.cos(2 * DEG), abs(v) * math.sin(2 * DEG)
        return ContactState(vx=vx, vy=vy, omega=vx / re, gamma=0.0, yaw_rate=0.0, fz=fz)
    return 4.0, at


def _standstill(seed=1, noise=1e-3):
    rng = np.random.default_rng(seed)

    def at(t, re, fz):
        n = rng.normal(0.0, noise, 4)   # m/s, m/s, rad/s, rad/s
        return ContactState(vx=n[0], vy=n[1], omega=n[2], gamma=0.0, yaw_rate=n[3], fz=fz)
    return 60.0, at


MANEUVERS = {
    "lateral": lambda: _slips(report_alpha, lambda t: 0.0),
    "combined": lambda: _slips(report_alpha, report_kappa),
    "constant": lambda: _slips(lambda t: 5 * DEG, lambda t: 0.05, duration=4.0),
    "step_steer": lambda: _slips(lambda t: 5 * DEG if t >= 0.5 else 0.0, lambda t: 0.0,
                                 duration=2.0),
    "braking": _braking,
    "reversing": _reversing,
    "standstill": _standstill,
}


def run(maneuver: str, params: tire_properties.TireParameters, dt: float = 0.01,
        fz: float = 8000.0, model: str = "transient", progress: bool = False,
        **tire_options) -> dict[str, np.ndarray]:
    """Run a maneuver; returns the CSV columns as arrays (plus vx, omega, sigma_*, flags)."""
    if maneuver not in MANEUVERS:
        raise ValueError(f"unknown maneuver {maneuver!r}; one of {', '.join(MANEUVERS)}")
    if not dt > 0.0:
        raise ValueError(f"--dt must be positive, is {dt}")
    duration, inputs = MANEUVERS[maneuver]()
    tire = Tire(params, model=model, **tire_options)
    re = mf.effective_rolling_radius(tire.coeffs, fz, 0.0)
    n = int(round(duration / dt))
    names = COLUMNS + ("vx", "omega", "sigma_kappa", "sigma_alpha", "flags")
    out = {k: np.empty(n + 1) for k in names}
    started, shown = time.monotonic(), 0
    for i in range(n + 1):
        t = i * dt
        o = tire.step(dt if i else 0.0, inputs(t, re, fz))
        for k, v in (("t", t), ("alpha", o.alpha), ("kappa", o.kappa), ("fz", o.fz),
                     ("fx", o.fx), ("fy", o.fy), ("mz", o.mz), ("mx", o.mx), ("my", o.my),
                     ("alpha_t", o.alpha_t), ("kappa_t", o.kappa_t), ("vx", o.vx),
                     ("omega", o.omega), ("sigma_kappa", o.sigma_kappa),
                     ("sigma_alpha", o.sigma_alpha), ("flags", o.flags)):
            out[k][i] = v
        if progress and n >= 20000 and (i * 10) // n > shown:
            shown = (i * 10) // n
            print(f"tire-rig: {maneuver} {model}: {10 * shown:3d} % "
                  f"({time.monotonic() - started:.1f} s)", file=sys.stderr)
    return out
