"""Relaxation lengths and low-speed damping with the scaling factors MFeval's grids leave at 1.

The grids' files all have LSGKP = LSGAL = LGAY = 1, so a dropped factor is invisible there.
The truths here are the definitions of those factors (MF-Tyre / PAC2002: LSGKP and LSGAL
multiply the relaxation lengths, LGAY multiplies the camber the lateral model sees,
gamma* = gamma LGAY) applied to MFeval's columns:

- LSGKP = 1.3, LSGAL = 0.7: sigma_kappa = 1.3 MFeval sigmax, sigma_alpha = 0.7 MFeval sigmay;
- LGAY = 0.5 at gamma = 6 deg is the tyre at gamma* = 3 deg: sigma_alpha (report eq. 27, and
  eq. 29 with |K_ya(gamma*)|) and the K_ya of the low-speed damping (eq. 24) are MFeval's at
  3 deg (the MF 5.2 file's PKY3 = 0.944 makes K_ya depend on the camber);
- the pacejka form (eq. 28-29) with given carcass stiffnesses for the scaled tyre:
  sigma_kappa = K_xk / C_Fx, sigma_alpha = |K_ya| / C_Fy with MFeval's K_xk, K_ya;
- above FZMAX the lengths are those at FZMAX (relaxation.py: the load is limited the way the
  Magic Formula limits it; MFeval's useMode 111 saturates Fz at FZMAX), and they differ from
  the unlimited eq. 26-27 by hand.
"""
import math

import pytest

from tire_model import magic_formula as mf, relaxation
from tire_model.kinematics import ContactState
from tire_model.transient import Tire

DEG = math.pi / 180.0
D_LOW = 770.0     # N s/m at standstill: report eq. 23, 2 x 385
LOADS = (2000.0, 6000.0, 10000.0)


def _row(grid, fz, gamma_deg):
    at = grid[(grid["in_Fz_N"] == fz) & (grid["in_gamma_deg"] == gamma_deg)
              & (grid["in_kappa"] == 0.0) & (grid["in_alpha_deg"] == 0.0)]
    assert len(at) == 1
    return at[0]


def test_the_grid_files_leave_these_factors_at_one(p52, scaled):
    for p in (p52, scaled):
        assert all(p.values[k] == 1.0 for k in ("LSGKP", "LSGAL", "LGAY"))


@pytest.mark.parametrize("fz", LOADS)
@pytest.mark.parametrize("gamma_deg", [0.0, 3.0])
def test_lsgkp_and_lsgal_scale_the_relaxation_lengths(grid52, p52, fz, gamma_deg):
    row = _row(grid52, fz, gamma_deg)
    c = mf.Coefficients(p52.with_values(LSGKP=1.3, LSGAL=0.7))
    sk, sa = relaxation.relaxation_lengths(c, fz, gamma_deg * DEG)
    assert sk == pytest.approx(1.3 * row["sigmax"], rel=1e-12)
    assert sa == pytest.approx(0.7 * row["sigmay"], rel=1e-12)


@pytest.mark.parametrize("fz", LOADS)
def test_lgay_scales_the_camber_of_the_lateral_relaxation_length(grid52, p52, fz):
    row = _row(grid52, fz, 3.0)
    assert abs(row["sigmay"] / _row(grid52, fz, 0.0)["sigmay"] - 1.0) > 0.01
    c = mf.Coefficients(p52.with_values(LGAY=0.5))
    assert relaxation.relaxation_lengths(c, fz, 6.0 * DEG)[1] == pytest.approx(row["sigmay"],
                                                                             rel=1e-12)


@pytest.mark.parametrize("fz", LOADS)
def test_standstill_damping_takes_k_ya_at_the_scaled_camber(grid52, p52, fz):
    row = _row(grid52, fz, 3.0)
    vy = 0.05
    tire = Tire(p52.with_values(LGAY=0.5))
    out = tire.step(0.0, ContactState(vx=0.0, vy=vy, omega=0.0, gamma=6.0 * DEG,
                                      yaw_rate=0.0, fz=fz))
    assert math.tan(out.alpha_t) == pytest.approx(D_LOW * vy / abs(row["Kya"]), rel=1e-9)


@pytest.mark.parametrize("fz", LOADS)
@pytest.mark.parametrize("gamma_deg,lgay", [(0.0, 1.0), (3.0, 1.0), (6.0, 0.5)])
def test_pacejka_form_of_the_scaled_tyre_is_mfevals_stiffness_over_the_carcass(
        scaled_grid, scaled, fz, gamma_deg, lgay):
    cfx, cfy = 3.5e5, 1.6e5          # N/m, given by the user
    row = _row(scaled_grid, fz, 3.0 if gamma_deg else 0.0)
    c = mf.Coefficients(scaled.with_values(LGAY=lgay))
    sk, sa = relaxation.relaxation_lengths(c, fz, gamma_deg * DEG, form="pacejka",
                                           c_fx=cfx, c_fy=cfy)
    assert sk == pytest.approx(row["Kxk"] / cfx, rel=1e-12)
    assert sa == pytest.approx(abs(row["Kya"]) / cfy, rel=1e-12)
    tire = Tire(scaled.with_values(LGAY=lgay), relaxation_form="pacejka", c_fx=cfx, c_fy=cfy)
    assert tire.sigmas(fz, gamma_deg * DEG) == pytest.approx((sk, sa), rel=1e-15)


def _eq26_27(v, fz, gamma):
    """Report eq. 26-27 by hand (MF 5.2 file, LFZO = 1: F'z0 = FNOMIN), no load limit."""
    fz0 = v["FNOMIN"] * v["LFZO"]
    dfz = (fz - fz0) / fz0
    sk = (fz * (v["PTX1"] + v["PTX2"] * dfz) * math.exp(-v["PTX3"] * dfz)
          * v["UNLOADED_RADIUS"] / fz0 * v["LSGKP"])
    sa = (v["PTY1"] * math.sin(2.0 * math.atan(fz / (v["PTY2"] * fz0)))
          * (1.0 - v["PKY3"] * abs(gamma * v["LGAY"])) * v["UNLOADED_RADIUS"] * v["LSGAL"])
    return sk, sa


@pytest.mark.parametrize("gamma_deg", [0.0, 3.0])
def test_relaxation_lengths_above_fzmax_are_those_at_fzmax(p52, p61, gamma_deg):
    v = p52.values
    assert v["LFZO"] == 1.0
    c = mf.Coefficients(p52)
    fzmax, g = v["FZMAX"], gamma_deg * DEG
    at_max = relaxation.relaxation_lengths(c, fzmax, g)
    assert at_max == pytest.approx(_eq26_27(v, fzmax, g), rel=1e-12)
    above = _eq26_27(v, 1.4 * fzmax, g)
    assert abs(above[0] / at_max[0] - 1.0) > 0.05
    assert relaxation.relaxation_lengths(c, 1.4 * fzmax, g) == at_max
    c61 = mf.Coefficients(p61)              # MF 6.1: the pacejka form with the file's carcass
    f61 = p61.values["FZMAX"]
    assert (relaxation.relaxation_lengths(c61, 1.4 * f61, g)
            == relaxation.relaxation_lengths(c61, f61, g))
    assert relaxation.relaxation_lengths(c61, 0.9 * f61, g) != \
        relaxation.relaxation_lengths(c61, f61, g)
