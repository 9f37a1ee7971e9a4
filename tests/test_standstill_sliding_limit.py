"""The standstill sliding limit of the contact deflections, against MFeval's mu and stiffness.

README "Model" / transient.py: at standstill nothing relaxes the deflection, so the contact
spring integrates the slip velocity until it reaches the friction limit; then the contact
slides: |kappa'| <= mu_x Fz / K_xk and |tan alpha'| <= mu_y Fz / |K_ya| (widening as
1 / (1 - |V_x| / VXLOW), which is 1 at V_x = 0). With the low-speed damping off
(``low_speed_damping=0``) the transient slips are the deflections over the relaxation
lengths (eq. 19-20), so a wheel spinning on the spot, or pushed sideways, ends exactly at
those limits. mu_x, mu_y, K_xk and K_ya are taken from MFeval's grid for the same file and
load (independent of our code; none of them depends on the speed without LMUV). The MF 5.2
file's mu_x and mu_y differ (0.918 against 0.960 at 4 kN, 0.894 against 0.862 at 8 kN), so
each limit is its own friction.
"""
import math

import pytest

from tire_model.kinematics import ContactState
from tire_model.transient import Tire

DT, STEPS = 0.001, 2000


def _mfeval(grid, fz):
    r = grid[(grid["in_Fz_N"] == fz) & (grid["in_gamma_deg"] == 0)][0]
    return r["mux"], r["muy"], r["Kxk"], r["Kya"]


def _settle(tire, cs):
    for _ in range(STEPS):
        out = tire.step(DT, cs)
    return out


@pytest.mark.parametrize("fz", [4000.0, 8000.0])
@pytest.mark.parametrize("spin", [2.0, -3.0])
def test_wheel_spinning_on_the_spot_slides_at_mu_x(grid52, p52, fz, spin):
    mux, muy, kxk, _ = _mfeval(grid52, fz)
    assert abs(mux / muy - 1.0) > 0.03
    tire = Tire(p52, low_speed_damping=0.0)
    out = _settle(tire, ContactState(vx=0.0, vy=0.0, omega=spin, gamma=0.0, yaw_rate=0.0,
                                     fz=fz))
    assert out.flags & 256                                # sliding_limit (README flags)
    assert out.kappa_t == pytest.approx(math.copysign(mux * fz / kxk, spin), rel=1e-12)
    assert out.alpha_t == 0.0


@pytest.mark.parametrize("fz", [4000.0, 8000.0])
@pytest.mark.parametrize("vy", [0.05, -0.2])
def test_wheel_pushed_sideways_at_standstill_slides_at_mu_y(grid52, p52, fz, vy):
    _, muy, _, kya = _mfeval(grid52, fz)
    tire = Tire(p52, low_speed_damping=0.0)
    out = _settle(tire, ContactState(vx=0.0, vy=vy, omega=0.0, gamma=0.0, yaw_rate=0.0,
                                     fz=fz))
    assert out.flags & 256
    assert math.tan(out.alpha_t) == pytest.approx(math.copysign(muy * fz / abs(kya), vy),
                                                  rel=1e-12)
    assert out.kappa_t == 0.0


@pytest.mark.parametrize("scale", [0.6, 1.3])
def test_friction_scale_scales_both_sliding_limits(scaled_grid, scaled, scale):
    """``friction_scale`` multiplies LMUX and LMUY (Tire docstring, README): the peak friction
    coefficients mu_x, mu_y are proportional to them (MF 5.2: mu = (PD1 + PD2 dfz) LMU) while
    K_xk and K_ya do not contain them, so each limit is ``scale`` times MFeval's. The scaled
    tyre has LMUX 0.9 and LMUY 1.1, so a scale applied to the wrong factor shows."""
    fz = 4000.0
    assert scaled.values["LMUX"] != scaled.values["LMUY"]
    mux, muy, kxk, kya = _mfeval(scaled_grid, fz)
    spin = Tire(scaled, low_speed_damping=0.0, friction_scale=scale)
    out = _settle(spin, ContactState(vx=0.0, vy=0.0, omega=2.0, gamma=0.0, yaw_rate=0.0,
                                     fz=fz))
    assert out.kappa_t == pytest.approx(scale * mux * fz / kxk, rel=1e-12)
    push = Tire(scaled, low_speed_damping=0.0, friction_scale=scale)
    out = _settle(push, ContactState(vx=0.0, vy=0.05, omega=0.0, gamma=0.0, yaw_rate=0.0,
                                     fz=fz))
    assert math.tan(out.alpha_t) == pytest.approx(scale * muy * fz / abs(kya), rel=1e-12)


@pytest.mark.parametrize("vy", [0.05, -0.2])
def test_the_sliding_limit_is_friction_also_under_nonlinear_relaxation(grid52, p52, vy):
    """The limit is on the slip (friction over stiffness), not on the deflection: with eq. 25
    shortening sigma_alpha near the friction peak, a wheel pushed sideways still slides at
    tan alpha' = mu_y Fz / |K_ya|."""
    fz = 4000.0
    _, muy, _, kya = _mfeval(grid52, fz)
    tire = Tire(p52, low_speed_damping=0.0, nonlinear=True)
    out = _settle(tire, ContactState(vx=0.0, vy=vy, omega=0.0, gamma=0.0, yaw_rate=0.0,
                                     fz=fz))
    assert out.flags & 256
    assert out.sigma_alpha < 0.9 * tire.sigmas(fz, 0.0)[1]     # eq. 25 is at work
    assert math.tan(out.alpha_t) == pytest.approx(math.copysign(muy * fz / abs(kya), vy),
                                                  rel=1e-12)
