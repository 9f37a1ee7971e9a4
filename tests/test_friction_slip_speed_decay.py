"""Friction that decays with the slip speed, LMUV ([P] 4.E7; MF-Tyre equation manual):

    lambda*_mu,x = LMUX / (1 + LMUV V_s / V0),  lambda*_mu,y = LMUY / (1 + LMUV V_s / V0)

with V_s = sqrt(V_sx^2 + V_sy^2), V_sx = -kappa |V_x|, V_sy = -tan(alpha) |V_x| ([P] 4.E3,
4.E5) and V0 = LONGVL. The degressive factor of 4.E8 has A_mu = 1 in the MF-Tyre manual
(MFeval too), so lambda'_mu = lambda*_mu.

Every tyre the project has (shipped and third-party) has LMUV = 0, so no oracle grid sees
this term. The truth here is the equation itself: the tyre with LMUV > 0 must give the very
same forces and moments as the tyre with LMUV = 0 whose LMUX and LMUY are replaced by the
decayed values computed by hand in the test. That holds wherever the manual uses lambda_mu
(D_x, D_y, the combined-slip and the moment terms): all of them see the same replaced value.
"""
import math

import pytest

from tire_model import magic_formula as mf, tire_properties

from .conftest import shared_path

DEG = math.pi / 180.0
LMUV = 0.4
# (Fz [N], kappa, alpha [deg], gamma [deg], Vx [m/s]): slip speeds from 0.3 to 14 m/s
POINTS = [(4000.0, 0.05, 0.0, 0.0, 16.0), (4000.0, 0.0, 6.0, 0.0, 25.0),
          (6000.0, -0.12, -4.0, 2.0, 10.0), (3000.0, 0.3, 10.0, -3.0, 30.0),
          (5000.0, 0.02, -1.0, 1.0, -12.0)]
FIELDS = ("fx", "fy", "mx", "my", "mz")


def _files():
    return [("default_car.tir", tire_properties.shipped_file("default_car.tir")),
            ("MagicFormula61", shared_path("tir", "MagicFormula61_Parameters.tir")),
            ("PAC2002 HMMWV", shared_path("tir", "HMMWV_Pac02Tire.tir"))]


@pytest.mark.parametrize("index", range(3), ids=["default_car", "MF6.1", "PAC2002"])
@pytest.mark.parametrize("point", POINTS, ids=[f"p{i}" for i in range(len(POINTS))])
def test_lmuv_decays_friction_with_the_slip_speed(index, point):
    _, path = _files()[index]
    # LMUX != LMUY, so that each direction's factor must be the right one
    p = tire_properties.load(path).with_values(LMUX=0.9, LMUY=1.1)
    fz, kappa, alpha_deg, gamma_deg, vx = point
    alpha, gamma = alpha_deg * DEG, gamma_deg * DEG
    v0 = p.values["LONGVL"]
    vs = math.hypot(kappa * abs(vx), math.tan(alpha) * abs(vx))        # [P] 4.E3, 4.E5
    decay = 1.0 + LMUV * vs / v0                                         # [P] 4.E7
    lmux, lmuy = 0.9, 1.1
    decayed = mf.Coefficients(p.with_values(LMUV=LMUV))
    by_hand = mf.Coefficients(p.with_values(LMUV=0.0, LMUX=lmux / decay, LMUY=lmuy / decay))
    plain = mf.Coefficients(p.with_values(LMUV=0.0))
    args = (fz, kappa, alpha, gamma, vx)
    got = mf.evaluate(decayed, *args)
    want = mf.evaluate(by_hand, *args)
    ref = mf.evaluate(plain, *args)
    for f in FIELDS:
        assert getattr(got, f) == pytest.approx(getattr(want, f), rel=1e-12, abs=1e-9), f
    # and the decay is really seen (the point slides enough to feel the friction)
    assert abs(got.fx - ref.fx) + abs(got.fy - ref.fy) > 1.0


def test_lmuv_leaves_a_free_rolling_tyre_alone(default_params):
    """V_s = 0 (kappa = alpha = 0): no decay at any LMUV."""
    got = mf.evaluate(mf.Coefficients(default_params.with_values(LMUV=2.0)),
                      4000.0, 0.0, 0.0, 0.05, 20.0)
    want = mf.evaluate(mf.Coefficients(default_params.with_values(LMUV=0.0)),
                       4000.0, 0.0, 0.0, 0.05, 20.0)
    for f in FIELDS:
        assert getattr(got, f) == getattr(want, f), f
