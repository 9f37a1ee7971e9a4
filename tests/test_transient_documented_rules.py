"""Rules of the transient model the README states, checked on their own.

- README "Model": the low-speed damping (report eq. 23-24) "may bring a slip to zero but never
  reverses its sign";
- README flags: ``low_speed_damping`` (128) "the low-speed damping of report eq. 23-24
  acted": D_low = k (1 + cos(pi |V_x| / VXLOW)) / 2 is zero from VXLOW on, so it does not act
  there (and does just below);
- README: inflation pressure "limited to PRESMIN..PRESMAX" (flag 512 ``pressure_limited``),
  and by default the file's INFLPRES, its increment measured from NOMPRES (MF 6.1 eq. 4.E2b:
  dpi = (p - p_i0) / p_i0, p_i0 = NOMPRES). The referee is MFeval's pressure grid (P given
  to it): relaxation lengths of eq. 28-29 at that pressure;
- a tyre only pushes on the road: with the wheel moving away from the road faster than the
  spring can carry the vertical damping, or an MF 6.1 tyre barely touching it, the load is
  0, never negative, and zero load is no contact (README flags: airborne, "Fz = 0, no
  forces"). Found by this test: such a tyre gave NaN forces (the file's FZMIN is 0, so its
  MF 6.1 relaxation lengths are 0 at zero load: 0 / 0 slips); fixed in transient.step_wheel.
"""
import math

import pytest

from tire_model.kinematics import ContactState
from tire_model.transient import AIRBORNE, LOW_SPEED_DAMPING, Tire


def _standstill(omega=0.0, vy=0.0, fz=4000.0, vx=0.0):
    return ContactState(vx=vx, vy=vy, omega=omega, gamma=0.0, yaw_rate=0.0, fz=fz)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_damping_brings_a_slip_to_zero_but_never_reverses_it(default_params, sign):
    tire = Tire(default_params)
    sk, sa = tire.sigmas(4000.0, 0.0)
    tire.state.u = sign * 1e-4 * sk                   # kappa' = +-1e-4
    tire.state.v_alpha = sign * 1e-4 * sa             # tan alpha' = +-1e-4
    # the slip velocities push the other way, hard: damping alone would be -+ 0.1 and more
    out = tire.step(0.0, _standstill(omega=-sign * 40.0, vy=-sign * 0.5))
    assert out.flags & LOW_SPEED_DAMPING
    assert out.kappa_t == 0.0 and out.alpha_t == 0.0
    # pushing the same way, the damping adds to the slip (reference: the same state undamped)
    tire = Tire(default_params)
    tire.state.u, tire.state.v_alpha = sign * 1e-4 * sk, sign * 1e-4 * sa
    out = tire.step(0.0, _standstill(omega=sign * 0.5, vy=sign * 0.01))
    assert sign * out.kappa_t > 1e-4 and sign * out.alpha_t > 1e-4


def test_damping_acts_below_vxlow_and_not_from_vxlow_on(default_params):
    vxlow = default_params.values["VXLOW"]
    for vx, acts in ((0.999 * vxlow, True), (vxlow, False), (1.001 * vxlow, False),
                     (-vxlow, False), (-0.5 * vxlow, True)):
        tire = Tire(default_params)
        out = tire.step(0.001, _standstill(omega=vx / 0.3 * 0.9, vy=0.01, vx=vx))
        assert bool(out.flags & LOW_SPEED_DAMPING) == acts, vx


def _mfeval_sigmas(grid, pressure, fz):
    at = grid[(grid["in_P_Pa"] == pressure) & (grid["in_Fz_N"] == fz)
              & (grid["in_gamma_deg"] == 0.0) & (grid["in_kappa"] == 0.0)
              & (grid["in_alpha_deg"] == 0.0)]
    assert len(at) == 1
    return at[0]["sigmax"], at[0]["sigmay"]


@pytest.mark.parametrize("asked,limit", [(520000.0, 400000.0), (150000.0, 200000.0)])
def test_pressure_outside_presmin_presmax_is_limited(grid61_pressure, p61, asked, limit):
    assert (p61.values["PRESMIN"], p61.values["PRESMAX"]) == (200000.0, 400000.0)
    tire = Tire(p61, pressure=asked)
    for fz in (2000.0, 6000.0, 10000.0):
        assert tire.sigmas(fz, 0.0) == pytest.approx(_mfeval_sigmas(grid61_pressure, limit, fz),
                                                     rel=1e-12)


def test_default_pressure_is_the_files_inflpres_from_nompres(grid61_pressure, p61):
    p = p61.with_values(INFLPRES=330000.0)            # NOMPRES stays 260 kPa
    assert p.values["NOMPRES"] == 260000.0
    tire = Tire(p)
    for fz in (2000.0, 6000.0, 10000.0):
        assert tire.sigmas(fz, 0.0) == pytest.approx(
            _mfeval_sigmas(grid61_pressure, 330000.0, fz), rel=1e-12)


@pytest.mark.parametrize("which", ["p52", "p61"])
@pytest.mark.parametrize("pen,rate", [(1e-3, -50.0), (5e-5, 0.0)])
def test_a_tyre_with_no_load_carries_no_force(request, which, pen, rate):
    """Leaving the road fast (the rebound damping outweighs the spring), or barely touching
    it (MF 6.1: the deflection is measured from the free radius R_omega = R0 (Q_RE0 + ...),
    0.1 mm inside R0 at low spin, so 0.05 mm of penetration deflects nothing): the load is 0,
    which is no contact (README flags: airborne, "Fz = 0, no forces"), never NaN forces."""
    p = request.getfixturevalue(which)
    assert p.values["VERTICAL_DAMPING"] > 0.0
    tire = Tire(p)
    cs = ContactState(vx=5.0, vy=0.1, omega=5.0 / 0.31, gamma=0.0, yaw_rate=0.0, fz=None,
                      penetration=pen, penetration_rate=rate)
    if which == "p52" and rate == 0.0:
        assert tire.vertical_load(cs)[0] > 0.0       # MF 5.2: linear spring from R0
        return
    assert tire.vertical_load(cs)[0] == 0.0
    out = tire.step(0.001, cs)
    assert out.fz == 0.0 and out.fx == 0.0 and out.fy == 0.0 and out.mz == 0.0
    assert out.flags & AIRBORNE


def test_no_damping_acts_on_a_wheel_off_the_road(default_params):
    """README flags: 128 "the low-speed damping of report eq. 23-24 acted", 64 airborne "no
    forces": at standstill in the air nothing is damped (there is no contact to damp)."""
    tire = Tire(default_params)
    for fz in (0.0, -10.0):
        out = tire.step(0.001, _standstill(omega=3.0, vy=0.2, fz=fz))
        assert out.flags & AIRBORNE and not out.flags & LOW_SPEED_DAMPING
        assert out.kappa_t == 0.0 and out.alpha_t == 0.0 and out.fx == 0.0
