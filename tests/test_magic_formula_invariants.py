"""Physical invariants of the steady-state Magic Formula (our shipped symmetric tyre)."""
import math

import numpy as np
import pytest

from tire_model import frames, magic_formula as mf

V = 16.6


def test_symmetric_tyre_is_odd_in_slip(default_coeffs):
    a = np.radians(np.linspace(0.5, 20, 40))
    r1 = mf.evaluate_array(default_coeffs, 4000.0, 0.0, a, 0.0, V)
    r2 = mf.evaluate_array(default_coeffs, 4000.0, 0.0, -a, 0.0, V)
    np.testing.assert_allclose(r1.fy, -r2.fy, rtol=1e-12)
    np.testing.assert_allclose(r1.mz, -r2.mz, rtol=1e-12)
    # PEX4 makes driving and braking differ on purpose; without it Fx is odd in kappa
    c = mf.Coefficients(default_coeffs.params.with_values(PEX4=0.0))
    k = np.linspace(0.01, 1, 40)
    np.testing.assert_allclose(mf.evaluate_array(c, 4000.0, k, 0.0, 0.0, V).fx,
                               -mf.evaluate_array(c, 4000.0, -k, 0.0, 0.0, V).fx, rtol=1e-12)


def test_sign_convention_iso_w(default_coeffs):
    r = mf.evaluate(default_coeffs, 4000.0, 0.05, math.radians(3), 0.0, V)
    assert r.fx > 0 and r.fy < 0 and r.mz > 0 and r.my < 0   # README "Frames and signs"


def test_forces_bounded_by_friction(default_coeffs):
    fz = np.array([500.0, 2000.0, 4000.0, 8000.0])[:, None, None]
    k = np.linspace(-1, 1, 41)[None, :, None]
    a = np.radians(np.linspace(-30, 30, 61))[None, None, :]
    r = mf.evaluate_array(default_coeffs, fz, k, a, 0.0, V)
    assert np.all(np.abs(r.fx) <= r.mux * r.fz * (1 + 1e-12))
    assert np.all(np.abs(r.fy) <= r.muy * r.fz * (1 + 1e-12))
    assert np.all(np.isfinite(r.mz))


def test_zero_load_gives_zero_force(default_coeffs):
    r = mf.evaluate(default_coeffs, 0.0, 0.2, 0.1, 0.01, V)
    assert (r.fx, r.fy, r.mz, r.mx, r.my) == (0.0, 0.0, 0.0, 0.0, 0.0)


def test_slip_stiffness_is_the_slope_at_zero(default_coeffs):
    h = 1e-7
    fx = mf.evaluate_array(default_coeffs, 4000.0, np.array([-h, h]), 0.0, 0.0, V).fx
    fy = mf.evaluate_array(default_coeffs, 4000.0, 0.0, np.array([-h, h]), 0.0, V).fy
    r = mf.evaluate(default_coeffs, 4000.0, 0.0, 0.0, 0.0, V)
    assert (fx[1] - fx[0]) / (2 * h) == pytest.approx(r.kxk, rel=1e-6)
    assert (fy[1] - fy[0]) / (2 * h) == pytest.approx(r.kya, rel=1e-6)


def test_limits_saturate_and_flag(default_coeffs):
    r = mf.evaluate(default_coeffs, 20000.0, 3.0, 2.0, 0.5, V)
    inside = mf.evaluate(default_coeffs, default_coeffs.FZMAX, default_coeffs.KPUMAX,
                         default_coeffs.ALPMAX, default_coeffs.CAMMAX, V)
    assert r.fx == inside.fx and r.fy == inside.fy
    for bit in ("fz_above_max", "kappa_limited", "alpha_limited", "gamma_limited"):
        assert r.flags & mf.FLAGS[bit], bit
    assert not inside.flags


def test_low_speed_fades_offsets_and_flags(default_coeffs):
    r = mf.evaluate(default_coeffs, 4000.0, 0.0, 0.0, 0.0, 0.0)
    assert r.flags & mf.FLAGS["low_speed"]
    assert r.fx == 0.0 and r.fy == 0.0 and r.mz == 0.0 and r.my == 0.0


def test_uncombined_mode_ignores_the_other_slip(default_coeffs):
    c3 = mf.Coefficients(default_coeffs.params, use_mode=3)
    a = mf.evaluate(c3, 4000.0, 0.3, 0.1, 0.0, V)
    b = mf.evaluate(c3, 4000.0, 0.3, 0.0, 0.0, V)
    c = mf.evaluate(c3, 4000.0, 0.0, 0.1, 0.0, V)
    assert a.fx == b.fx and a.fy == c.fy
    comb = mf.evaluate(default_coeffs, 4000.0, 0.3, 0.1, 0.0, V)
    assert abs(comb.fx) < abs(a.fx) and abs(comb.fy) < abs(a.fy)   # friction ellipse


def test_use_mode_force_selection(default_coeffs):
    only_x = mf.evaluate(mf.Coefficients(default_coeffs.params, use_mode=1), 4e3, .1, .1, 0, V)
    only_y = mf.evaluate(mf.Coefficients(default_coeffs.params, use_mode=2), 4e3, .1, .1, 0, V)
    assert only_x.fy == only_x.mz == only_x.mx == 0.0 and only_x.fx != 0.0
    assert only_y.fx == only_y.my == 0.0 and only_y.fy != 0.0


@pytest.mark.parametrize("file_side,mounted,expected", [
    ("LEFT", "left", 1), ("LEFT", "right", -1), ("RIGHT", "left", -1),
    ("RIGHT", "right", 1), ("SYMMETRIC", "right", 1), ("LEFT", None, 1)])
def test_side_sign(file_side, mounted, expected):
    assert frames.side_sign(file_side, mounted) == expected
    assert frames.side_sign(file_side, mounted, use_mode_mirrored=True) == -expected


def test_mirroring_is_a_reflection(default_params):
    # an asymmetric tyre: ply-steer and conicity offsets make left and right differ
    p = default_params.with_values(PHY1=0.003, PVY1=0.02, QHZ1=0.002, QSX1=0.01)
    left = mf.Coefficients(p, side=1)
    right = mf.Coefficients(p, side=-1)
    for k, a, g in [(0.1, 0.05, 0.02), (-0.3, -0.1, 0.0), (0.0, 0.0, 0.0)]:
        l = mf.evaluate(left, 4000.0, k, a, g, V)
        r = mf.evaluate(right, 4000.0, k, -a, -g, V)
        assert r.fx == pytest.approx(l.fx, rel=1e-12, abs=1e-9)
        assert r.my == pytest.approx(l.my, rel=1e-12, abs=1e-9)
        for ch in ("fy", "mx", "mz"):
            assert getattr(r, ch) == pytest.approx(-getattr(l, ch), rel=1e-12, abs=1e-9)
    assert mf.evaluate(left, 4000.0, 0, 0, 0, V).fy != mf.evaluate(right, 4000.0, 0, 0, 0, V).fy
