"""Report eq. 25 at a steady large slip angle on a cambered wheel, against MFeval's Fy curve.

As in test_nonlinear_sigma_at_large_slip, but at gamma = 3 deg: eq. 25 takes the slope of the
steady-state side force of the tyre as it is, at its camber (the camber shifts and reshapes
the Fy curve: S_Hy, S_Vy, K_ya with PKY3), so at a constant slip angle (alpha' = alpha,
gamma' = gamma) the ratio of the nonlinear to the linear (eq. 27 at that camber) relaxation
length is |dFy / dtan(alpha)| / |K_ya| of MFeval's gamma = 3 deg rows, kappa 0, Fz 4 kN
(fourth-order central difference over +-2 deg, times cos^2(alpha); tolerance 1e-3, that
difference's own error, as in the uncambered test).
"""
import math

import numpy as np
import pytest

from tire_model.kinematics import ContactState
from tire_model.transient import Tire

FZ, VX, GAMMA_DEG = 4000.0, 16.6, 3.0


@pytest.fixture(scope="module")
def curves(grid52):
    out = {}
    for g in (0.0, GAMMA_DEG):
        sel = grid52[(grid52["in_Fz_N"] == FZ) & (grid52["in_gamma_deg"] == g)
                     & (grid52["in_kappa"] == 0)]
        assert np.all(np.diff(sel["in_alpha_deg"]) == 1.0)
        out[g] = sel
    return out


def _slope_ratio(curve, deg):
    fy, i, h = curve["Fy"], int(np.flatnonzero(curve["in_alpha_deg"] == deg)[0]), math.radians(1)
    dfda = (-fy[i + 2] + 8 * fy[i + 1] - 8 * fy[i - 1] + fy[i - 2]) / (12 * h)
    return abs(dfda * math.cos(math.radians(deg)) ** 2 / curve["Kya"][i])


@pytest.mark.parametrize("deg", [8, 11, -9, -12])
def test_nonlinear_relaxation_length_follows_the_cambered_slope(curves, p52, deg):
    expected = _slope_ratio(curves[GAMMA_DEG], deg)
    assert abs(expected / _slope_ratio(curves[0.0], deg) - 1.0) > 0.01   # camber matters here
    curve = curves[GAMMA_DEG]
    re = float(curve["Re"][0])               # MF 5.2: R_e depends on Fz only; free rolling
    gamma = math.radians(GAMMA_DEG)
    cs = ContactState(vx=VX, vy=VX * math.tan(math.radians(deg)), omega=VX / re, gamma=gamma,
                      yaw_rate=0.0, fz=FZ)
    out = {}
    for nonlinear in (False, True):
        tire = Tire(p52, nonlinear=nonlinear)
        for _ in range(3000):                 # 3 s at 16.6 m/s: many relaxation lengths
            out[nonlinear] = tire.step(0.001, cs)
    assert out[True].alpha_t == pytest.approx(math.radians(deg), rel=1e-9)
    assert out[True].gamma_t == pytest.approx(gamma, rel=1e-9)
    ratio = out[True].sigma_alpha / out[False].sigma_alpha
    print(f"alpha {deg} deg, gamma 3 deg: ratio {ratio:.5f}, MFeval slope {expected:.5f}")
    assert ratio == pytest.approx(expected, rel=1e-3)
