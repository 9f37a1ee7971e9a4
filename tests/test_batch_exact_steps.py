"""The batched core (batch.advance, advance_groups) against the exact step response.

Each wheel has a constant slip input at 16.6 m/s, so its transient slips follow the exact
solution of the relaxation ODEs (report eq. 11, 14, 19-20): kappa'(t) = kappa (1 -
exp(-V t / sigma_kappa)), tan alpha'(t) = tan alpha (1 - exp(-V t / sigma_alpha)), with t the
model time the wheel has been stepped over and V = |V_x|. The rules of batch.py (module and advance
docstrings): a wheel without input in a substep is not stepped; the first step of a fresh
wheel has length zero (its first input served as is, undeflected); ``stepped`` counts the
steps; a state that leaves the reals is reset, counted in ``resets``, its output row NaN,
and the wheel starts again fresh. The wheels have different loads, slips and activity, so
a wheel stepped with another's row, or not at all, shows.
"""
import math

import numpy as np
import pytest

from tire_model.batch import TireBatch
from tire_model.kinematics import contact_from_slips
from tire_model.transient import (N_INPUT, O_ALPHA_T, O_KAPPA, O_KAPPA_T, O_SIGMA_ALPHA,
                                  O_SIGMA_KAPPA, O_VX, Tire, input_row)

V, DT = 16.6, 0.002
WHEELS = [(3000.0, 0.02, 0.0), (6000.0, 0.0, 0.03), (8000.0, -0.01, -0.02)]  # Fz, kappa, alpha


def _batch(p, nonlinear=False):
    tires = [Tire(p, nonlinear=nonlinear) for _ in WHEELS]
    inputs = np.zeros((len(WHEELS), N_INPUT))
    for i, (fz, kappa, alpha) in enumerate(WHEELS):
        input_row(contact_from_slips(V, kappa, alpha, 0.0, fz, p.UNLOADED_RADIUS), inputs[i])
    b = TireBatch(tires)
    b.fresh[:] = True
    return b, inputs


def _check(out, i, t):
    """Wheel i's output row after model time t against the exact step response."""
    _, kappa, alpha = WHEELS[i]
    sk, sa, vx = out[O_SIGMA_KAPPA], out[O_SIGMA_ALPHA], abs(out[O_VX])
    assert vx == pytest.approx(V, rel=1e-3)        # |V_x| = V cos(alpha)
    # kappa: the kinematic slip the tyre sees with its own rolling radius (eq. 1; the input
    # spin came from R0), constant over the run
    assert out[O_KAPPA] != 0.0
    assert out[O_KAPPA_T] == pytest.approx(-math.expm1(-vx * t / sk) * out[O_KAPPA], rel=1e-9,
                                           abs=1e-15)
    assert math.tan(out[O_ALPHA_T]) == pytest.approx(-math.expm1(-vx * t / sa) * math.tan(alpha),
                                                     rel=1e-9, abs=1e-15)


def test_wheels_without_input_are_not_stepped_and_the_others_are(default_params):
    b, rows = _batch(default_params)
    # substeps x wheels: wheel 0 misses substeps 1-2, wheel 2 substep 0 (the others run)
    active = np.array([[True, True, False], [False, True, True], [False, True, True],
                       [True, True, True]])
    inputs = np.ascontiguousarray(np.broadcast_to(rows, (len(active), *rows.shape)))
    b.advance(inputs, active, DT)
    assert list(b.stepped) == [2, 4, 3]
    assert not b.fresh.any() and not b.resets.any()
    for i, n in enumerate(b.stepped):
        _check(b.out[i], i, (n - 1) * DT)            # the first step has length zero


def test_groups_record_each_wheel_after_each_group(default_params):
    b, rows = _batch(default_params)
    active = np.array([[True, True, True], [True, False, True], [True, True, True],
                       [False, False, True], [False, True, True]])
    counts = np.array([2, 3])
    inputs = np.ascontiguousarray(np.broadcast_to(rows, (len(active), *rows.shape)))
    record = b.advance_groups(inputs, active, DT, counts)
    assert record.shape[:2] == (2, len(WHEELS))
    steps_after = np.cumsum([active[:2].sum(axis=0), active[2:].sum(axis=0)], axis=0)
    assert steps_after.tolist() == [[2, 1, 2], [3, 3, 5]]
    assert list(b.stepped) == [3, 3, 5]
    for j in range(2):
        for i in range(len(WHEELS)):
            _check(record[j, i], i, (steps_after[j, i] - 1) * DT)


@pytest.mark.parametrize("nonlinear", [False, True])
def test_a_wheel_that_left_the_reals_starts_again_undeflected(default_params, nonlinear):
    b, rows = _batch(default_params, nonlinear)
    inputs = np.ascontiguousarray(np.broadcast_to(rows, (5, *rows.shape)))
    active = np.ones((5, len(WHEELS)), dtype=bool)
    b.advance(inputs, active, DT)
    b.state[1, 0] = math.inf                            # wheel 1's deflection u leaves the reals
    b.advance(inputs[:1], active[:1], DT)
    assert list(b.resets) == [0, 1, 0]
    assert np.isnan(b.out[1]).all()
    assert b.fresh.tolist() == [False, True, False]
    b.advance(inputs, active, DT)                       # 5 more: the first of length zero
    assert list(b.resets) == [0, 1, 0]
    assert list(b.stepped) == [11, 10, 11]
    _check(b.out[0], 0, 10 * DT)             # alpha = 0: eq. 25 leaves sigma_alpha as it is
    if not nonlinear:
        _check(b.out[2], 2, 10 * DT)
        _check(b.out[1], 1, 4 * DT)
    else:                       # eq. 25 changes sigma_alpha with alpha': finite and growing
        assert np.isfinite(b.out[1]).all() and 0.0 < b.out[1, O_ALPHA_T] < 0.03


def test_reset_of_one_wheel_leaves_the_others(default_params):
    b, rows = _batch(default_params)
    inputs = np.ascontiguousarray(np.broadcast_to(rows, (4, *rows.shape)))
    b.advance(inputs, np.ones((4, len(WHEELS)), dtype=bool), DT)
    before = b.state.copy()
    b.reset(1)
    assert (b.state[0] == before[0]).all() and (b.state[2] == before[2]).all()
    assert b.tires[1].get_state() == Tire(default_params).get_state()
