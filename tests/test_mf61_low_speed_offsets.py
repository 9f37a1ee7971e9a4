"""MF 6.1 below VXLOW: every offset fades with the same factor (the low-speed grid is MF 5.2).

MFeval's low-speed treatment (../shared/oracle/README.md, [T] of magic_formula): below VXLOW
the offsets S_Hx, S_Vx, S_Hy, S_Vy, S_Vyk, the trail and the residual torque are multiplied
by 1 - W_vlow = 0.5 (1 - cos(pi |Vx| / VXLOW)); the slips themselves are faded too, unless
reduce_slips is off (the transient model's path, where the deflection states do it). So at
|Vx| < VXLOW with reduce_slips off, the forces and moments Fx, Fy, Mx, Mz, the trail and Mzr
of the MF 6.1 file are those at full speed of the same tyre with every scaling factor of
those offsets times that factor:
LHX, LVX (S_Hx, S_Vx), LHY, LVY (S_Hy, S_Vy; also S_Hy0, S_Vy0 of F'y, 4.E74), LKYC (the
camber offsets S_Vyg and K_yg0 gamma / K_ya of S_Hy, 4.E27-4.E30), LVYKA (S_Vyk), LTR (t)
and LRES, LKZC (D_r of Mzr, 4.E47). Each offset is linear in its factor, so the equality is
exact up to cos(alpha') = Vx / (V_c + 1e-6) (4.E6a), which differs by ~1e-6 between the two
speeds. The MF 6.1 forms of S_Hy / S_Vy and F'y have no low-speed grid: MagicFormula52's
low-speed grid pins only the MF 5.2 forms.
"""
import math

import pytest

from tire_model import magic_formula as mf, tire_properties
from tire_model.coefficients import Coefficients

from .conftest import shared_path

V = 16.6
FACTORS = ("LHX", "LVX", "LHY", "LVY", "LKYC", "LVYKA", "LTR", "LRES", "LKZC")
POINTS = [(4000.0, 0.05, math.radians(-4.0), math.radians(3.0)),
          (7000.0, -0.1, math.radians(6.0), math.radians(-2.0)),
          (2500.0, 0.0, 0.0, math.radians(4.0))]


@pytest.fixture(scope="module")
def p61():
    return tire_properties.load(shared_path("tir", "MagicFormula61_Parameters.tir"))


@pytest.mark.parametrize("vx", [0.3, 0.6, -0.6])
@pytest.mark.parametrize("fz,kappa,alpha,gamma", POINTS)
def test_offsets_fade_with_one_factor(p61, vx, fz, kappa, alpha, gamma):
    v = p61.values
    fade = 0.5 * (1.0 - math.cos(math.pi * abs(vx) / v["VXLOW"]))
    assert 0.2 < fade < 0.8 and all(v[k] == 1.0 for k in FACTORS)
    slow = mf.evaluate(Coefficients(p61), fz, kappa, alpha, gamma, vx, reduce_slips=False)
    faded = Coefficients(p61.with_values(**{k: fade for k in FACTORS}))
    fast = mf.evaluate(faded, fz, kappa, alpha, gamma, math.copysign(V, vx),
                       reduce_slips=False)
    unfaded = mf.evaluate(Coefficients(p61), fz, kappa, alpha, gamma, math.copysign(V, vx))
    assert slow.flags & mf.LOW_SPEED
    for f in ("fx", "fy", "mx", "mz", "t", "mzr"):
        assert getattr(slow, f) == pytest.approx(getattr(fast, f), rel=1e-5, abs=1e-6), f
    assert abs(slow.fy - unfaded.fy) > 1.0 and abs(slow.mz - unfaded.mz) > 0.05
