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

:func:`frequency_response` (``tire-rig frequency``): the slip-angle sine sweep of report
section 4.1, Fy / alpha as gain and phase against the first-order lag 1 / (1 + j w tau) with
tau = sigma_alpha / |V_x|.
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
from .batch import TireBatch
from .transient import I_VY, N_INPUT, O_FY, Tire, input_row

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


# --- frequency response (report section 4.1) ----------------------------------------------
FREQ_COLUMNS = ("speed", "fz", "amplitude", "nonlinear", "f", "gain", "phase_deg",
                "theory_gain", "theory_phase_deg", "sigma_alpha", "c_alpha")
SWEEP_HZ = (0.5, 0.7, 1.0, 1.5, 2.0, 3.0, 5.0, 7.0, 10.0, 12.0, 15.0, 20.0)


def sine_response(params, f: float, speed: float, fz: float, amplitude: float,
                  nonlinear: bool = False, settle_cycles: int = 1, cycles: int = 2,
                  steps_per_cycle: int = 200, **tire_options) -> tuple[float, float, float]:
    """First harmonic of Fy for tan(alpha) = tan(amplitude) sin(2 pi f t) at ``speed`` [m/s]
    (free rolling, load ``fz`` [N], camber 0): (|Fy_1| [N], phase of -Fy_1 against the input
    [rad], sigma_alpha [m] at the load). The sine is given as V_y = V_x tan(alpha), so that
    the model's input tan(alpha) is an exact sine; the tyre settles for ``settle_cycles`` and
    at least 6 time constants, then Fy is fitted over ``cycles`` whole periods by least
    squares to c0 + a sin + b cos."""
    tire = Tire(params, nonlinear=nonlinear, **tire_options)
    re = mf.effective_rolling_radius(tire.coeffs, fz, 0.0)
    sigma = tire.sigmas(fz, 0.0)[1]
    w = 2.0 * math.pi * f
    dt = min(2e-3, 1.0 / (f * steps_per_cycle))
    period = 1.0 / f
    settle = max(settle_cycles * period, 6.0 * sigma / speed)
    settle = math.ceil(settle / period) * period
    n_settle, n_fit = int(round(settle / dt)), int(round(cycles * period / dt))
    amp = math.tan(amplitude)
    n = n_settle + n_fit
    # the whole run in one compiled call of the batched core (the first step has length
    # zero, as Tire.step(0.0) gives it); only V_y changes from step to step (math.sin:
    # numpy's sin may round differently)
    inputs = np.empty((n, 1, N_INPUT))
    input_row(ContactState(vx=speed, vy=0.0, omega=speed / re, gamma=0.0, yaw_rate=0.0,
                           fz=fz), inputs[0, 0])
    inputs[:, 0] = inputs[0, 0]
    inputs[:, 0, I_VY] = [speed * amp * math.sin(w * (i * dt)) for i in range(n)]
    batch = TireBatch([tire])
    batch.fresh[:] = True
    out = batch.advance_groups(inputs, np.ones((n, 1), dtype=np.bool_), dt,
                               np.ones(n, dtype=np.int64))
    ts = np.array([i * dt for i in range(n_settle, n)])
    fys = out[n_settle:, 0, O_FY].copy()
    A = np.column_stack((np.ones(n_fit), np.sin(w * ts), np.cos(w * ts)))
    _, a, b = np.linalg.lstsq(A, fys, rcond=None)[0]
    # -Fy_1 = -(a sin + b cos) = g sin(w t + phi)
    return math.hypot(a, b), math.atan2(-b, -a), sigma


def frequency_response(params, speeds=(10.0, 20.0, 30.0), loads=(4000.0, 8000.0),
                       freqs=SWEEP_HZ, amplitude: float = 0.1 * DEG, nonlinear: bool = False,
                       **tire_options) -> dict[str, np.ndarray]:
    """Bode data of Fy / tan(alpha) for every speed, load and frequency (columns
    FREQ_COLUMNS): ``gain`` is |Fy_1| / (C_alpha tan(amplitude)), with C_alpha the first
    harmonic of the steady-state tyre (kinematic slips, no lag) at the same amplitude per
    unit tan(alpha): the cornering stiffness at a small amplitude, the describing function
    of the saturating curve at a large one. ``phase_deg`` is the lag of -Fy behind the slip
    angle. The theory is the first-order lag with tau = sigma_alpha / |V_x| (report eq. 14,
    26-27): gain 1 / sqrt(1 + (w tau)^2), phase -atan(w tau)."""
    rows = []
    steady = {k: v for k, v in tire_options.items() if k != "model"}
    for v in speeds:
        for fz in loads:
            c_alpha = sine_response(params, 1.0, v, fz, amplitude, model="steady",
                                    **steady)[0] / math.tan(amplitude)
            for f in freqs:
                g, ph, sigma = sine_response(params, f, v, fz, amplitude, nonlinear,
                                             **tire_options)
                wt = 2.0 * math.pi * f * sigma / v
                rows.append((v, fz, amplitude, float(nonlinear), f,
                             g / (c_alpha * math.tan(amplitude)), math.degrees(ph),
                             1.0 / math.sqrt(1.0 + wt * wt), -math.degrees(math.atan(wt)),
                             sigma, c_alpha))
    arr = np.array(rows, dtype=float)
    return {k: arr[:, i] for i, k in enumerate(FREQ_COLUMNS)}
