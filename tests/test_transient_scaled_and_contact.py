"""Transient model with non-unit scaling factors, camber under eq. 25, and zero load.

Independent truths:

- low-speed damping (report eq. 23-24) with a scaled tyre (LFZO 0.85: F'z0 differs from
  FNOMIN): at standstill, in a step of zero length (no deflection yet), the transient slips
  are the damping terms alone, kappa' = D_low (-V_sx) / K_xk and tan alpha' = D_low V_y /
  |K_ya| with D_low = 770 N s/m; K_xk and K_ya are MFeval's for that file and load;
- the longitudinal relaxation length of a PAC2002 file, report eq. 26, by hand from the
  .tir coefficients (F'z0 = LFZO FNOMIN), and the time constant sigma_kappa / |V_x| it
  gives a step in slip (exact: the ODE input is constant);
- steady state of the camber deflection ODE (eq. 16, 21): gamma' = gamma, also when eq. 25
  rescales sigma_alpha (sigma_alpha differs from sigma_alpha0 there);
- zero load is no contact (README flags: airborne "Fz = 0, no forces"): no friction holds a
  deflection, so the carcass springs back, whether Fz = 0 is prescribed or comes from zero
  penetration.
"""
import math

import numpy as np
import pytest

from tire_model import magic_formula as mf, relaxation, tire_properties
from tire_model.kinematics import ContactState, contact_from_slips
from tire_model.transient import AIRBORNE, LOW_SPEED_DAMPING, Tire

from .conftest import shared_path
from .test_oracle_extended import _with_format

DEG = math.pi / 180.0
D_LOW = 770.0     # N s/m at standstill: report eq. 23, 2 x 385


def _mfeval_row(grid, fz, gamma_deg=0.0):
    return grid[(grid["in_Fz_N"] == fz) & (grid["in_gamma_deg"] == gamma_deg)][0]


@pytest.mark.parametrize("fz", [2000.0, 4000.0, 10000.0])
def test_standstill_damping_uses_the_scaled_tyres_slip_stiffnesses(scaled, scaled_grid, fz):
    row = _mfeval_row(scaled_grid, fz)
    assert scaled.values["LFZO"] != 1.0 and scaled.values["LKX"] != 1.0
    omega, vy = 2.0, 0.05
    tire = Tire(scaled)
    out = tire.step(0.0, ContactState(vx=0.0, vy=vy, omega=omega, gamma=0.0, yaw_rate=0.0,
                                      fz=fz))
    assert out.flags & LOW_SPEED_DAMPING
    assert tire.state.u == 0.0 and tire.state.v_alpha == 0.0   # no time: no deflection
    vsx = 0.0 - omega * out.re                                  # eq. 6-7 at V_x = 0
    assert out.kappa_t == pytest.approx(-D_LOW * vsx / row["Kxk"], rel=1e-9)
    assert math.tan(out.alpha_t) == pytest.approx(D_LOW * vy / abs(row["Kya"]), rel=1e-9)


def _eq26(v, fz):
    """Report eq. 26 by hand: sigma_kappa = Fz (PTX1 + PTX2 dfz) exp(-PTX3 dfz) (R0 / F'z0)
    LSGKP, dfz = (Fz - F'z0) / F'z0, F'z0 = LFZO FNOMIN."""
    fz0p = v["FNOMIN"] * v["LFZO"]
    dfz = (fz - fz0p) / fz0p
    return (fz * (v["PTX1"] + v["PTX2"] * dfz) * math.exp(-v["PTX3"] * dfz)
            * (v["UNLOADED_RADIUS"] / fz0p) * v["LSGKP"])


@pytest.mark.parametrize("fz", [3000.0, 8000.0])
def test_pac2002_longitudinal_relaxation_length_and_time_constant(tmp_path, fz):
    src = shared_path("oracle", "mfeval", "MagicFormula52_scaled.tir")
    p = tire_properties.load(_with_format(src, str(tmp_path / "scaled_pac2002.tir"), True))
    assert p.format == "PAC2002" and p.values["LFZO"] == 0.85
    sigma = _eq26(p.values, fz)
    c = mf.Coefficients(p)
    assert relaxation.relaxation_lengths(c, fz)[0] == pytest.approx(sigma, rel=1e-12)
    # a step in slip at 16.6 m/s: kappa'(t) = kappa (1 - exp(-V t / sigma_kappa)), eq. 11, 19
    v, kappa, dt = 16.6, 0.03, 0.002
    tire = Tire(p)
    cs = contact_from_slips(v, kappa, 0.0, 0.0, fz, tire.params.UNLOADED_RADIUS)
    for n in range(1, 41):
        out = tire.step(dt, cs)
        # out.kappa: the slip the tyre sees with its own rolling radius (eq. 1)
        assert out.kappa_t == pytest.approx(out.kappa * -math.expm1(-v * n * dt / sigma),
                                            rel=1e-9)


def test_mf_tyre_relaxation_lengths_match_mfeval_with_lfzo(scaled, scaled_grid):
    c = mf.Coefficients(scaled)
    for fz in (2000.0, 6000.0, 10000.0):
        for gamma_deg in (0.0, 3.0):
            row = _mfeval_row(scaled_grid, fz, gamma_deg)
            sk, sa = relaxation.relaxation_lengths(c, fz, gamma_deg * DEG)
            assert sk == pytest.approx(row["sigmax"], rel=1e-12)
            assert sa == pytest.approx(row["sigmay"], rel=1e-12)


@pytest.mark.parametrize("alpha_deg", [8.0, -12.0])
def test_camber_slip_settles_at_the_camber_under_nonlinear_relaxation(p52, alpha_deg):
    gamma, fz, v = 3.0 * DEG, 4000.0, 16.6
    tire = Tire(p52, nonlinear=True)
    sa0 = tire.sigmas(fz, gamma)[1]
    cs = contact_from_slips(v, 0.0, alpha_deg * DEG, gamma, fz, p52.UNLOADED_RADIUS)
    for _ in range(1500):                   # 3 s: > 40 time constants sigma_alpha0 / V
        out = tire.step(0.002, cs)
    assert out.sigma_alpha < 0.8 * sa0      # eq. 25 is at work: the slope is past its peak
    assert out.gamma_t == pytest.approx(gamma, rel=1e-9)
    assert out.alpha_t == pytest.approx(out.alpha, rel=1e-9)


def _deflected(p52):
    tire = Tire(p52)
    cs = contact_from_slips(16.6, 0.05, 5 * DEG, 2 * DEG, 4000.0, p52.UNLOADED_RADIUS)
    for _ in range(200):
        tire.step(0.002, cs)
    s = tire.state
    assert min(abs(s.u), abs(s.v_alpha), abs(s.v_gamma)) > 1e-4
    return tire, cs


@pytest.mark.parametrize("how", ["prescribed Fz = 0", "prescribed Fz < 0", "no penetration"])
def test_zero_load_releases_the_carcass(p52, how):
    tire, cs = _deflected(p52)
    fz, pen = {"prescribed Fz = 0": (0.0, 0.0), "prescribed Fz < 0": (-5.0, 0.0),
               "no penetration": (None, 0.0)}[how]
    lifted = ContactState(vx=cs.vx, vy=cs.vy, omega=cs.omega, gamma=cs.gamma, yaw_rate=0.0,
                          fz=fz, penetration=pen, centre_to_contact=cs.centre_to_contact)
    out = tire.step(0.002, lifted)
    assert out.flags & AIRBORNE
    assert out.fz == 0.0
    assert (out.fx, out.fy, out.mz) == (0.0, 0.0, 0.0)
    s = tire.state
    assert (s.u, s.v_alpha, s.v_gamma, s.v_phi) == (0.0, 0.0, 0.0, 0.0)
    assert np.isfinite(out.kappa_t) and out.kappa_t == 0.0 and out.alpha_t == 0.0
