"""Losing contact, and relaxation lengths at the edges of the load range.

Truths:
- airborne, nothing touches the road: the whole carcass springs back (every deflection state
  of report eq. 11-18 is zero), so every transient slip of that step is zero, camber and
  spin included, and the wheel lands undeflected;
- report eq. 27: sigma_alpha = PTY1 sin(2 atan(Fz / (PTY2 F'z0))) (...) R0 LSGAL, with
  F'z0 = LFZO FNOMIN ([P] 4.E1): it peaks, at PTY1 R0 LSGAL, where Fz = PTY2 LFZO FNOMIN;
- relaxation.py: the load is limited to FZMIN..FZMAX as the model's valid range, so below
  FZMIN a relaxation length is the one at FZMIN (never shrinking to zero in contact).
"""
import math

import pytest

from tire_model import kinematics as K, relaxation
from tire_model.transient import AIRBORNE, Tire

DEG = math.pi / 180.0


def test_airborne_step_relaxes_every_deflection(default_params):
    tire = Tire(default_params)
    rolling = K.ContactState(vx=15.0, vy=1.0, omega=52.0, gamma=4 * DEG, yaw_rate=0.3,
                             fz=4000.0)
    for _ in range(200):
        out = tire.step(0.005, rolling)
    assert abs(out.gamma_t) > 0.01 and abs(out.alpha_t) > 0.01 and abs(out.phi_t) > 1e-3
    up = K.ContactState(vx=15.0, vy=1.0, omega=52.0, gamma=4 * DEG, yaw_rate=0.3,
                        penetration=-0.01)
    out = tire.step(0.005, up)
    assert out.flags & AIRBORNE
    assert (out.kappa_t, out.alpha_t, out.gamma_t, out.phi_t) == (0.0, 0.0, 0.0, 0.0)
    s = tire.get_state()
    assert (s.u, s.v_alpha, s.v_gamma, s.v_phi) == (0.0, 0.0, 0.0, 0.0)


def test_sigma_alpha_peaks_at_pty2_times_the_scaled_nominal_load(default_params):
    p = default_params.with_values(LFZO=0.8)
    v = p.values
    tire = Tire(p, relaxation_form="pac2002")
    peak_fz = v["PTY2"] * v["LFZO"] * v["FNOMIN"]
    assert v["FZMIN"] < peak_fz < v["FZMAX"]
    peak = tire.sigmas(peak_fz, 0.0)[1]
    assert peak == pytest.approx(v["PTY1"] * v["UNLOADED_RADIUS"] * v["LSGAL"], rel=1e-12)
    for f in (0.9, 0.99, 1.01, 1.1):
        assert tire.sigmas(f * peak_fz, 0.0)[1] < peak


@pytest.mark.parametrize("form", ["pac2002", "pacejka"])
def test_relaxation_lengths_below_fzmin_are_those_at_fzmin(default_params, form):
    kw = {} if form == "pac2002" else {"c_fx": 4.0e5, "c_fy": 1.5e5}
    tire = Tire(default_params, relaxation_form=form, **kw)
    fzmin = default_params.values["FZMIN"]
    at_min = tire.sigmas(fzmin, 0.02)
    assert min(at_min) > 0.0
    for fz in (0.5 * fzmin, 0.1 * fzmin, 1.0):
        assert tire.sigmas(fz, 0.02) == at_min
    assert relaxation.relaxation_lengths(tire.coeffs, 0.5 * fzmin, 0.02, form=form,
                                         **kw) == at_min
