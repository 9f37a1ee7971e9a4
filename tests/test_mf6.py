"""MF 6.1 / 6.2: pressure, turn slip and the 6.2 file, against physical expectations.

The steady-state equations themselves are refereed by the MFeval grid (test_oracle.py);
MFeval's grid has neither pressure variation nor turn slip, so those are tested here
against what the physics and the equations' own structure require.
"""

import numpy as np
import pytest

from tire_model.cli import evaluate as tire_eval

from tire_model import magic_formula as mf, tire_properties, maneuvers

from .conftest import shared_path

V = 16.6


@pytest.fixture(scope="module")
def p62():
    return tire_properties.load(shared_path("tir", "MagicFormula62_Parameters.tir"))


def test_mf62_loads_and_has_the_mf61_forces(p61, p62):
    assert p62.format == "MF6.2" and p61.format == "MF6.1"
    c1, c2 = mf.Coefficients(p61, use_mode=4), mf.Coefficients(p62, use_mode=4)
    k = np.linspace(-1, 1, 21)[:, None]
    a = np.radians(np.linspace(-15, 15, 31))[None, :]
    r1 = mf.evaluate_array(c1, 5000.0, k, a, 0.02, V)
    r2 = mf.evaluate_array(c2, 5000.0, k, a, 0.02, V)
    for ch in ("fx", "fy", "mx", "my", "mz"):
        np.testing.assert_array_equal(getattr(r1, ch), getattr(r2, ch))


def test_mf62_through_tire_eval_and_rig(tmp_path, p62):
    inp, out = tmp_path / "in.csv", tmp_path / "out.csv"
    inp.write_text("fz,kappa,alpha,gamma,vx,pressure\n4000,0.05,0.05,0,16.6,240000\n"
                   "4000,0.05,0.05,0,16.6,280000\n")
    path = shared_path("tir", "MagicFormula62_Parameters.tir")
    assert tire_eval.main(["--tir", path, "--input", str(inp), "--output", str(out)]) == 0
    got = np.genfromtxt(out, delimiter=",", names=True)
    assert np.all(np.isfinite(got["fy"])) and got["fy"][0] != got["fy"][1]
    d = maneuvers.run("lateral", p62, dt=0.01, fz=4000.0)     # relaxation: carcass stiffness
    assert np.all(np.isfinite(d["fy"])) and np.abs(d["fy"]).max() > 3000.0
    assert 0.05 < d["sigma_alpha"][-1] < 1.0 and 0.05 < d["sigma_kappa"][-1] < 1.0


def slope(c, p, h=1e-7):
    fy = [mf.evaluate(c, 5000.0, 0.0, a, 0.0, V, pressure=p).fy for a in (-h, h)]
    return (fy[1] - fy[0]) / (2 * h)


def test_pressure_sweep(p61):
    """Higher pressure: a stiffer carcass, so a larger rolling radius; the slip
    stiffnesses follow their pressure polynomials exactly; inputs outside PRESMIN..PRESMAX
    are limited and flagged; the file's INFLPRES is the default."""
    c = mf.Coefficients(p61, use_mode=4)
    ps = np.linspace(p61.PRESMIN, p61.PRESMAX, 9)
    res = [mf.evaluate(c, 5000.0, 0.0, 0.0, 0.0, V, pressure=p) for p in ps]
    re = [r.re for r in res]
    assert all(b > a for a, b in zip(re, re[1:]))
    for p, r in zip(ps, res):
        dpi = (p - p61.NOMPRES) / p61.NOMPRES
        ref = mf.evaluate(c, 5000.0, 0.0, 0.0, 0.0, V, pressure=p61.NOMPRES)
        assert r.kxk == pytest.approx(ref.kxk * (1 + p61.PPX1 * dpi + p61.PPX2 * dpi ** 2),
                                      rel=1e-12)
        assert r.mux == pytest.approx(ref.mux * (1 + p61.PPX3 * dpi + p61.PPX4 * dpi ** 2),
                                      rel=1e-12)
        # the slope of Fy near zero slip changes with pressure as K_ya does (ply-steer and
        # conicity offsets move the curve a little, so the ratio is compared)
        assert slope(c, p) / slope(c, p61.NOMPRES) == pytest.approx(r.kya / ref.kya, rel=2e-3)
    high = mf.evaluate(c, 5000.0, 0.1, 0.1, 0.0, V, pressure=2 * p61.PRESMAX)
    edge = mf.evaluate(c, 5000.0, 0.1, 0.1, 0.0, V, pressure=p61.PRESMAX)
    assert high.fy == edge.fy and high.flags & mf.FLAGS["pressure_limited"]
    assert mf.evaluate(c, 5000.0, 0.1, 0.1, 0.0, V).fy == \
        mf.evaluate(c, 5000.0, 0.1, 0.1, 0.0, V, pressure=p61.INFLPRES).fy


def test_turn_slip_off_at_zero_spin(p61):
    c4, c5 = mf.Coefficients(p61, use_mode=4), mf.Coefficients(p61, use_mode=5)
    for k, a in [(0.05, 0.03), (0.0, 0.0), (-0.2, -0.1), (0.5, 0.2)]:
        r4, r5 = mf.evaluate(c4, 4000.0, k, a, 0.0, V), mf.evaluate(c5, 4000.0, k, a, 0.0, V)
        for ch in ("fx", "fy", "mz", "mx", "my"):
            assert getattr(r5, ch) == pytest.approx(getattr(r4, ch), rel=1e-12, abs=1e-9)


def test_camber_acts_through_spin(p61):
    """With turn slip, camber enters through the spin it causes (phi = (1 - eps) Omega
    sin(gamma) / V, [P] 4.76) and its camber thrust scales with R0 phi ([P] 4.E80, 4.E88-89),
    while the free-rolling spin is Omega = V / R_e: the camber thrust equals the direct
    camber terms of the non-turn-slip model times R0 / R_e, within 0.5 %."""
    c4, c5 = mf.Coefficients(p61, use_mode=4), mf.Coefficients(p61, use_mode=5)
    ref = mf.evaluate(c4, 4000.0, 0.0, 0.0, 0.0, V)
    for g in (0.01, 0.02, -0.02):
        r4, r5 = mf.evaluate(c4, 4000.0, 0.0, 0.0, g, V), mf.evaluate(c5, 4000.0, 0.0, 0.0, g, V)
        assert r5.fy - ref.fy == pytest.approx((r4.fy - ref.fy) * p61.UNLOADED_RADIUS / ref.re,
                                               rel=0.005)


def test_turn_slip_pulls_towards_the_centre_and_reduces_peaks(p61):
    c5 = mf.Coefficients(p61, use_mode=5)
    base = mf.evaluate(c5, 4000.0, 0.0, 0.0, 0.0, V).fy
    # phit = -yaw rate / V: positive phit is a right turn; ISO y points left
    fy = [mf.evaluate(c5, 4000.0, 0.0, 0.0, 0.0, V, phit=pt).fy - base
          for pt in (0.05, 0.1, 0.2)]
    assert fy[0] < 0 and fy[2] < fy[1] < fy[0]           # to the right, growing
    assert mf.evaluate(c5, 4000.0, 0.0, 0.0, 0.0, V, phit=-0.1).fy - base > 0
    k = np.linspace(-1, 1, 201)
    a = np.radians(np.linspace(-20, 20, 201))
    peaks = [(np.abs(mf.evaluate_array(c5, 4000.0, k, 0.0, 0.0, V, phit=pt).fx).max(),
              np.abs(mf.evaluate_array(c5, 4000.0, 0.0, a, 0.0, V, phit=pt).fy).max())
             for pt in (0.0, 0.5, 1.0, 2.0)]
    assert all(b[0] < a_[0] and b[1] < a_[1] for a_, b in zip(peaks, peaks[1:]))
    big = mf.evaluate_array(c5, 4000.0, k, 0.1, 0.0, V, phit=20.0)
    assert np.all(np.isfinite(big.fx)) and np.all(np.isfinite(big.mz))


def test_turn_slip_needs_mf6_coefficients(default_params):
    with pytest.raises(ValueError, match="turn slip"):
        mf.Coefficients(default_params, use_mode=5)


def test_tire_eval_phit_column(tmp_path):
    path = shared_path("tir", "MagicFormula61_Parameters.tir")
    inp, out = tmp_path / "in.csv", tmp_path / "out.csv"
    inp.write_text("fz,kappa,alpha,gamma,vx,phit\n4000,0,0,0,16.6,0\n4000,0,0,0,16.6,0.1\n")
    assert tire_eval.main(["--tir", path, "--input", str(inp), "--output", str(out),
                           "--use-mode", "5"]) == 0
    got = np.genfromtxt(out, delimiter=",", names=True)
    assert got["fy"][1] < got["fy"][0]
    assert tire_eval.main(["--tir", path, "--input", str(inp), "--output", str(out)]) == 2


def test_mf61_vertical_model_matches_oracle():
    """Deflection, loaded radius and vertical stiffness of the MF 6.1 vertical model against
    MFeval's rho, Rl, Cz columns (at MFeval's own spin and forces)."""
    from tire_model import vertical
    from .conftest import load_oracle
    d = load_oracle("MagicFormula61_Parameters_useMode111.csv.gz")[::53]
    c = mf.Coefficients(tire_properties.load(shared_path("tir", "MagicFormula61_Parameters.tir")))
    for r in d:
        rho = vertical.deflection_61(c, r["in_Fz_N"], r["omega"], r["Fx"], r["Fy"])
        assert rho == pytest.approx(r["rho"], rel=1e-12)
        assert vertical.free_radius(c, r["omega"]) - rho == pytest.approx(r["Rl"], rel=1e-12)
        assert r["in_Fz_N"] / rho == pytest.approx(r["Cz"], rel=1e-12)
        assert vertical.vertical_force_61(c, rho, r["omega"], r["Fx"], r["Fy"]) == \
            pytest.approx(r["in_Fz_N"], rel=1e-12)


def test_mf62_vertical_model(p61, p62):
    """MF 6.2 loaded radius: inverse of its own force law; equal to MF 6.1's without camber
    and lateral force; with camber the tread's camber deflection carries part of the load, so
    the loaded radius grows with |gamma| at the same load."""
    from tire_model import vertical
    c1, c2 = mf.Coefficients(p61), mf.Coefficients(p62)
    for fz in (1000.0, 4000.0, 8000.0):
        rl = vertical.loaded_radius_62(c2, fz, 0.0, 50.0, 500.0, 0.0)
        assert vertical.vertical_force_62(c2, rl, 0.0, 50.0, 500.0, 0.0)[0] == \
            pytest.approx(fz, rel=1e-9)
        rl61 = vertical.free_radius(c1, 50.0) - vertical.deflection_61(c1, fz, 50.0, 500.0)
        assert rl == pytest.approx(rl61, rel=1e-9)
        rls = [vertical.loaded_radius_62(c2, fz, g, 50.0, 500.0) for g in (0.0, 0.02, 0.05, 0.1)]
        assert rls[0] == pytest.approx(rl, rel=1e-12)
        assert all(b > a for a, b in zip(rls, rls[1:]))
