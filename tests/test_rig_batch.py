"""tire-rig's sine responses run on the batched core (batch.advance_groups): the same numbers
as stepping one Tire step by step (a regression test of the batching, not of the physics:
tests/test_frequency_response.py checks that against the first-order theory)."""
import math

import numpy as np
import pytest

from tire_model import maneuvers, magic_formula as mf, tire_properties
from tire_model.kinematics import ContactState
from tire_model.transient import Tire


def _stepped(params, f, speed, fz, amplitude, nonlinear=False, **opts):
    """sine_response's Fy samples as Tire.step gives them, one call per step."""
    tire = Tire(params, nonlinear=nonlinear, **opts)
    re = mf.effective_rolling_radius(tire.coeffs, fz, 0.0)
    sigma = tire.sigmas(fz, 0.0)[1]
    w, dt, period = 2.0 * math.pi * f, min(2e-3, 1.0 / (f * 200)), 1.0 / f
    settle = math.ceil(max(period, 6.0 * sigma / speed) / period) * period
    n_settle, n_fit = int(round(settle / dt)), int(round(2 * period / dt))
    amp, fys = math.tan(amplitude), []
    for i in range(n_settle + n_fit):
        cs = ContactState(vx=speed, vy=speed * amp * math.sin(w * (i * dt)), omega=speed / re,
                          gamma=0.0, yaw_rate=0.0, fz=fz)
        o = tire.step(dt if i else 0.0, cs)
        if i >= n_settle:
            fys.append(o.fy)
    ts = np.array([i * dt for i in range(n_settle, n_settle + n_fit)])
    A = np.column_stack((np.ones(n_fit), np.sin(w * ts), np.cos(w * ts)))
    _, a, b = np.linalg.lstsq(A, np.array(fys), rcond=None)[0]
    return math.hypot(a, b), math.atan2(-b, -a), sigma


@pytest.mark.parametrize("f,speed,fz,amp,nonlinear,opts", [
    (1.0, 10.0, 4000.0, 0.1, False, {}),
    (7.0, 30.0, 8000.0, 3.0, True, {}),
    (0.5, 16.6, 6000.0, 5.0, False, {"model": "steady"}),
])
def test_batched_sine_response_equals_single_tire_steps(f, speed, fz, amp, nonlinear, opts):
    p = tire_properties.load(tire_properties.shipped_file("default_car.tir"))
    got = maneuvers.sine_response(p, f, speed, fz, amp * maneuvers.DEG, nonlinear, **opts)
    assert got == _stepped(p, f, speed, fz, amp * maneuvers.DEG, nonlinear, **opts)
