"""Report eq. 25 at a steady large slip angle, against the slope of MFeval's Fy curve.

With ``nonlinear=True`` the relaxation length follows the slope of the steady-state side
force at the transient slip angle alpha' (README "Model": eq. 25, sigma_alpha =
sigma_alpha0 |dFy / dtan(alpha')| / C_Falpha, between 5 % and 100 % of eq. 27's length). At a
constant slip angle alpha the deflection settles where tan(alpha') = tan(alpha), so alpha' =
alpha and the ratio of the nonlinear to the linear (eq. 27) relaxation length must be
|dFy / dtan(alpha)| / K_ya at alpha.

The truth: MFeval's MF 5.2 grid at Fz 4 kN, kappa 0, gamma 0 (1 deg steps): dFy / dalpha by the
fourth-order central difference over +-2 deg, times cos^2(alpha); K_ya its Kya column. The
tolerance 1e-3 is that numerical derivative's: the second-order difference at the same points
differs from the fourth-order one by 0.6-1.0 % (its own h^2 error), the fourth-order error is
smaller by about another h^2 factor, and the model agrees with it within 2e-4 at every point.
Between 8 and 12 deg the slope falls fast: evaluating it at tan(alpha) taken as an angle
instead of at alpha' moves the ratio by 1.2-4.6 %.

At gamma = 3 deg (test_nonlinear_relaxation_length_follows_the_cambered_slope) the slope is
that of the cambered tyre's Fy curve (camber shifts and reshapes it: S_Hy, S_Vy, K_ya with
PKY3): MFeval's gamma = 3 deg rows, and eq. 27's length at that camber; there gamma' must
settle at gamma too.
"""
import math

import numpy as np
import pytest

from tire_model.kinematics import ContactState
from tire_model.transient import Tire

FZ, VX = 4000.0, 16.6


def _curve(grid, gamma_deg):
    sel = grid[(grid["in_Fz_N"] == FZ) & (grid["in_gamma_deg"] == gamma_deg)
               & (grid["in_kappa"] == 0)]
    assert np.all(np.diff(sel["in_alpha_deg"]) == 1.0)
    return sel


@pytest.fixture(scope="module")
def curve(grid52):
    return _curve(grid52, 0.0)


@pytest.fixture(scope="module")
def cambered(grid52):
    return _curve(grid52, 3.0)


def _slope_ratio(curve, deg):
    """|dFy / dtan(alpha)| / K_ya at ``deg`` from MFeval's grid (fourth-order difference)."""
    fy, i, h = curve["Fy"], int(np.flatnonzero(curve["in_alpha_deg"] == deg)[0]), math.radians(1)
    dfda = (-fy[i + 2] + 8 * fy[i + 1] - 8 * fy[i - 1] + fy[i - 2]) / (12 * h)
    return abs(dfda * math.cos(math.radians(deg)) ** 2 / curve["Kya"][i])


def _settled(p, curve, deg, gamma):
    """Outputs of the linear and the nonlinear tyre after 3 s at a constant slip angle."""
    re = float(curve["Re"][0])               # MF 5.2: R_e depends on Fz only; free rolling
    cs = ContactState(vx=VX, vy=VX * math.tan(math.radians(deg)), omega=VX / re, gamma=gamma,
                      yaw_rate=0.0, fz=FZ)
    out = {}
    for nonlinear in (False, True):
        tire = Tire(p, nonlinear=nonlinear)
        for _ in range(3000):                 # 3 s at 16.6 m/s: many relaxation lengths
            out[nonlinear] = tire.step(0.001, cs)
    assert out[True].alpha_t == pytest.approx(math.radians(deg), rel=1e-9)
    return out


@pytest.mark.parametrize("deg", [8, 10, 12, -10, -12])
def test_nonlinear_relaxation_length_follows_the_slope_at_alpha(p52, curve, deg):
    out = _settled(p52, curve, deg, 0.0)
    assert abs(out[True].kappa) < 1e-9
    ratio = out[True].sigma_alpha / out[False].sigma_alpha
    assert 0.05 < ratio < 1.0
    assert ratio == pytest.approx(_slope_ratio(curve, deg), rel=1e-3)


@pytest.mark.parametrize("deg", [8, 11, -9, -12])
def test_nonlinear_relaxation_length_follows_the_cambered_slope(p52, curve, cambered, deg):
    expected = _slope_ratio(cambered, deg)
    assert abs(expected / _slope_ratio(curve, deg) - 1.0) > 0.01   # camber matters here
    gamma = math.radians(3.0)
    out = _settled(p52, cambered, deg, gamma)
    assert out[True].gamma_t == pytest.approx(gamma, rel=1e-9)
    ratio = out[True].sigma_alpha / out[False].sigma_alpha
    assert ratio == pytest.approx(expected, rel=1e-3)
