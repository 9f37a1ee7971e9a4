"""A tyre that loses its load for a step and lands again (README flags: airborne = "Fz = 0,
no forces"; the carcass springs back at once) carries finite forces on every later step and
relaxes to the steady state of eq. 11-14 (alpha' -> alpha), with the non-linear relaxation
of eq. 25 too. review4 F1: with eq. 25 the airborne step left sigma_alpha 0, and the landing
computed atan(0 / 0): NaN forces from then on (MF 6.x file with FZMIN 0)."""
import math

import pytest

from tire_model import tire_properties
from tire_model.kinematics import contact_from_slips
from tire_model.transient import Tire

from .conftest import shared_path

ALPHA = 0.08


@pytest.mark.parametrize("nonlinear", [False, True])
@pytest.mark.parametrize("how", ["prescribed", "penetration"])
def test_forces_finite_after_landing_and_alpha_settles(nonlinear, how):
    p = tire_properties.load(shared_path("tir", "MagicFormula61_Parameters.tir"))
    tire = Tire(p, nonlinear=nonlinear)
    on = contact_from_slips(15.0, 0.0, ALPHA, 0.0, 4000.0, 0.3)
    off = contact_from_slips(15.0, 0.0, ALPHA, 0.0, 0.0, 0.3)
    if how == "penetration":
        import dataclasses
        off = dataclasses.replace(off, fz=None, penetration=-0.01)
    for _ in range(50):
        tire.step(0.002, on)
    o = tire.step(0.002, off)
    assert o.fz == 0.0 and o.fy == 0.0 and o.alpha_t == 0.0
    for k in range(1500):
        o = tire.step(0.002, on)
        assert all(math.isfinite(v) for v in (o.fx, o.fy, o.mz, o.alpha_t)), k
    assert o.alpha_t == pytest.approx(ALPHA, rel=1e-6)
