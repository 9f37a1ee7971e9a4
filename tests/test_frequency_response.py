"""Frequency response of the lateral force (report section 4.1, `tire-rig frequency`).

Truth: the linear relaxation (report eq. 14 with sigma_alpha of eq. 26-29) is a first-order
lag of the slip angle with time constant sigma_alpha / |V_x|: gain 1 / sqrt(1 + (w tau)^2),
phase -atan(w tau). The sweep measures the first harmonic of Fy of the stepped model; the
theory uses only sigma_alpha and V_x.
"""
import csv
import math

import numpy as np
import pytest

from tire_model import maneuvers, tire_properties
from tire_model.cli import rig

from .conftest import shared_path

FREQS = (0.5, 2.0, 5.0, 10.0, 15.0)


def _check(d):
    gain_err = np.abs(d["gain"] / d["theory_gain"] - 1.0)
    phase_err = np.abs(d["phase_deg"] - d["theory_phase_deg"])
    print(f"max gain error {100 * gain_err.max():.3g} %, max phase error {phase_err.max():.3g} deg")
    # the issue asks 1 % and 1 deg; measured 0.008 % and 0.02 deg. A relaxation length off by
    # 1 % moves the gain by (w tau)^2 / (1 + (w tau)^2) %, so the bound is set where that shows
    assert gain_err.max() < 1e-3
    assert phase_err.max() < 0.1
    # the sweep reaches well into the lag: a model without relaxation would fail here
    assert d["theory_phase_deg"].min() < -30.0


def test_linear_relaxation_is_the_first_order_lag(default_params):
    d = maneuvers.frequency_response(default_params, speeds=(10.0, 30.0),
                                     loads=(3000.0, 8000.0), freqs=FREQS)
    _check(d)


def test_linear_relaxation_is_the_first_order_lag_for_the_report_tyre():
    p = tire_properties.load(shared_path("tir", "pac2002_235_60R16.tir"))
    _check(maneuvers.frequency_response(p, speeds=(16.6,), loads=(8000.0,), freqs=FREQS))


def test_nonlinear_relaxation_lags_less_at_large_amplitude(default_params):
    """Eq. 25 shortens sigma_alpha where the Fy curve flattens: at an 8 deg amplitude the
    non-linear relaxation lags clearly less than the linear one."""
    kw = dict(speeds=(16.6,), loads=(4000.0,), freqs=(2.0, 5.0), amplitude=8 * maneuvers.DEG)
    lin = maneuvers.frequency_response(default_params, **kw)
    nl = maneuvers.frequency_response(default_params, nonlinear=True, **kw)
    assert np.all(nl["phase_deg"] > lin["phase_deg"] + 2.0)
    assert np.all(lin["phase_deg"] < 0.0) and np.all(nl["phase_deg"] < 0.0)


def test_cli_writes_the_sweep(tmp_path):
    assert rig.main(["frequency", "--out", str(tmp_path), "--speeds", "20", "--loads", "5000",
                     "--freqs", "1,10", "--no-plot"]) == 0
    rows = list(csv.DictReader(open(tmp_path / "frequency.csv")))
    assert len(rows) == 6 and set(rows[0]) == set(maneuvers.FREQ_COLUMNS)
    small = [r for r in rows if math.isclose(float(r["amplitude"]), 0.1 * maneuvers.DEG)]
    for r in small:
        assert float(r["gain"]) == pytest.approx(float(r["theory_gain"]), rel=0.01)
    with pytest.raises(SystemExit):
        rig.main(["frequency", "--out", str(tmp_path), "--speeds", "0,1"])
