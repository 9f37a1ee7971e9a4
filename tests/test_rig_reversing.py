"""The test-rig helpers prescribe the slips they are asked for, driving backwards too.

Truth: the definition of longitudinal slip, report eq. 1 (kappa = -V_sx / |V_x| with
V_sx = V_x - omega R_e), and what it means physically: reversing (V_x < 0), kappa > 0 is a
braked wheel (it spins backwards slower than it travels), kappa < 0 a driven one (faster).
"""
import math

import pytest

from tire_model import kinematics as K

RE = 0.31


@pytest.mark.parametrize("v_abs", [16.6, -16.6, 0.4, -0.4])
@pytest.mark.parametrize("kappa", [-0.3, -0.05, 0.1, 0.5])
def test_contact_from_slips_prescribes_kappa_by_eq1(v_abs, kappa):
    cs = K.contact_from_slips(v_abs, kappa, 0.0, 0.0, 4000.0, RE)
    assert cs.vx == pytest.approx(v_abs, rel=1e-15)
    wheel_speed = cs.omega * RE                      # omega R_e [m/s]
    assert -(cs.vx - wheel_speed) / abs(cs.vx) == pytest.approx(kappa, rel=1e-12)
    # same sense of rotation as the travel (|kappa| < 1); braked (kappa < 0 forwards,
    # kappa > 0 backwards): slower than the travel, driven: faster
    assert wheel_speed * cs.vx > 0.0
    braked = kappa < 0.0 if v_abs > 0.0 else kappa > 0.0
    assert (abs(wheel_speed) < abs(cs.vx)) == braked


def test_reversing_braked_wheel_spins_slower_backwards():
    """Reversing at 10 m/s, kappa = +0.2: the wheel turns backwards at 8 m/s of tread speed."""
    cs = K.contact_from_slips(-10.0, 0.2, 0.0, 0.0, 4000.0, RE)
    assert cs.omega * RE == pytest.approx(-8.0, rel=1e-12)


@pytest.mark.parametrize("v_abs", [16.6, -16.6])
def test_upright_wheel_state_prescribes_kappa_by_eq1(v_abs):
    """The wheel-state helper (inverse of contact_from_wheel) agrees with eq. 1 reversing."""
    for kappa in (-0.2, 0.15):
        _, _, _, angular = K.upright_wheel_state(v_abs, 0.0, kappa, 0.3, RE)
        wheel_speed = angular[1] * RE
        assert -(v_abs - wheel_speed) / abs(v_abs) == pytest.approx(kappa, rel=1e-12)
