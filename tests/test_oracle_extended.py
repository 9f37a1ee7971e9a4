"""Steady-state Magic Formula against the extended MFeval 4.3.1 grids (../shared/oracle/mfeval).

Referee: MFeval run by a third party with useMode 111 (limits on, alpha not tan(alpha),
combined slip, no turn slip). Three grids beyond the forward-speed ones of test_oracle.py:

- low speed: MF 5.2, Vx 0.3 .. 3 m/s around VXLOW = 1 m/s (the low-speed reductions of
  kappa, alpha, the offsets, trail, Mzr and My);
- inflation pressure: MF 6.1, P = PRESMIN .. PRESMAX, pressure and wheel spin given;
- non-unit scaling factors: MagicFormula52_scaled.tir (LFZO 0.85 and 21 other factors),
  read from beside its grid. Its Mz needs the MF-Tyre (TNO) trail and moment arm
  (README "Aligning moment with LFZO != 1").
"""
import math
import os

import numpy as np
import pytest

from tire_model import magic_formula as mf, tire_properties

from .conftest import load_oracle, shared_path

TOL = 1e-6  # N, N m (issue 11: every channel)
CHANNELS = [("fx", "Fx"), ("fy", "Fy"), ("mx", "Mx"), ("my", "My"), ("mz", "Mz")]
INTERMEDIATES = [("t", "t", 1e-12), ("mzr", "Mzr", 1e-9), ("kya", "Kya", 1e-6),
                 ("kxk", "Kxk", 1e-6), ("mux", "mux", 1e-12), ("muy", "muy", 1e-12),
                 ("re", "Re", 1e-12)]
# grid -> (tir path parts, rows, extra inputs given to MFeval)
GRIDS = {
    "lowspeed": ("MagicFormula52_Parameters_lowspeed_useMode111.csv.gz",
                 ("tir", "MagicFormula52_Parameters.tir"), 1260, False),
    "pressure": ("MagicFormula61_Parameters_pressure_useMode111.csv.gz",
                 ("tir", "MagicFormula61_Parameters.tir"), 2970, True),
    "scaled": ("MagicFormula52_scaled_useMode111.csv.gz",
               ("oracle", "mfeval", "MagicFormula52_scaled.tir"), 2310, False),
}


def _run(name):
    grid, tir, rows, given = GRIDS[name]
    d = load_oracle(grid)
    c = mf.Coefficients(tire_properties.load(shared_path(*tir)), use_mode=4)
    extra = dict(omega=d["in_omega_radps"], pressure=d["in_P_Pa"]) if given else {}
    res = mf.evaluate_array(c, d["in_Fz_N"], d["in_kappa"], d["in_alpha_rad"],
                            d["in_gamma_rad"], d["in_Vx_mps"], **extra)
    assert len(d) == rows
    return d, res, c


@pytest.fixture(scope="module", params=sorted(GRIDS))
def oracle(request):
    return (request.param,) + _run(request.param)


@pytest.mark.parametrize("ours,theirs", CHANNELS)
def test_forces_and_moments_match_oracle(oracle, ours, theirs):
    name, d, res, _ = oracle
    err = np.abs(getattr(res, ours) - d[theirs])
    i = int(np.argmax(err))
    print(f"{name} {ours}: max |error| {err[i]:.3e} over {len(err)} points (row {i})")
    assert err[i] <= TOL, (f"{name} {ours} row {i}: ours {getattr(res, ours)[i]!r}, "
                           f"MFeval {d[theirs][i]!r}")


@pytest.mark.parametrize("ours,theirs,tol", INTERMEDIATES)
def test_intermediates_match_oracle(oracle, ours, theirs, tol):
    name, d, res, _ = oracle
    err = np.abs(getattr(res, ours) - d[theirs])
    assert err.max() <= tol * max(1.0, np.abs(d[theirs]).max()), f"{name} {ours}: {err.max():.3e}"


def test_low_speed_grid_exercises_the_reductions():
    """The grid is only a test of the low-speed model if it has slow, slipping points: the
    kappa MFeval used is kappa |Vx| / VXLOW there, and our reduced kappa is the same."""
    d, res, c = _run("lowspeed")
    slow = d["in_Vx_mps"] < c.VXLOW
    assert slow.sum() >= 400 and np.any(slow & (d["in_alpha_rad"] != 0.0))
    np.testing.assert_allclose(res.kappa, d["kappa"], atol=1e-15)
    np.testing.assert_allclose(d["kappa"][slow], (d["in_kappa"] * d["in_Vx_mps"])[slow]
                               / c.VXLOW, atol=1e-15)
    assert np.all(res.flags[slow] & mf.LOW_SPEED) and not np.any(res.flags[~slow] & mf.LOW_SPEED)


def test_pressure_grid_spans_the_file_range():
    d, _, c = _run("pressure")
    assert d["in_P_Pa"].min() == c.PRESMIN and d["in_P_Pa"].max() == c.PRESMAX
    assert len(set(d["in_P_Pa"])) == 5


def test_scaled_tire_is_read_from_beside_its_grid():
    path = shared_path("oracle", "mfeval", "MagicFormula52_scaled.tir")
    p = tire_properties.load(path)
    assert os.path.samefile(p.path, path)
    assert p.format == "MF5.2" and p.values["LFZO"] == 0.85
    factors = [k for k, v in p.values.items() if k.startswith("L") and v != 1.0
               and k not in ("LONGVL",)]
    assert len(factors) >= 22, factors


def _with_format(src, dst, pac2002):
    """The scaled file as a PAC2002 file (PROPERTY_FILE_FORMAT 'PAC2002', no FITTYP)."""
    out = []
    for line in open(src, encoding="utf-8", errors="replace"):
        key = line.split("=")[0].strip().upper()
        if pac2002 and key == "FITTYP":
            continue
        if pac2002 and key == "PROPERTY_FILE_FORMAT":
            line = "PROPERTY_FILE_FORMAT     ='PAC2002'\n"
        out.append(line)
    with open(dst, "w", encoding="utf-8") as fh:
        fh.writelines(out)
    return dst


def test_pac2002_file_keeps_the_book_trail_and_arm(tmp_path):
    """A PAC2002 file with LFZO != 1 follows Adams (the book forms 4.E42/4.E73 with F'z0 and
    4.E76 with Fy / F'z0), an MF-Tyre file follows TNO (t times LFZO, Fy / Fz0).

    Hand calculation from MFeval's own columns: MF 5.2 Mz = -t Fy' + Mzr + s Fx (4.E71 [A]).
    With MFeval's t, Mzr, Fy, Fx and s_TNO from the .tir coefficients, Fy' follows; the
    PAC2002 moment is then -(t / LFZO) Fy' + Mzr + s_book Fx."""
    src = shared_path("oracle", "mfeval", "MagicFormula52_scaled.tir")
    d = load_oracle("MagicFormula52_scaled_useMode111.csv.gz")
    p = tire_properties.load(_with_format(src, str(tmp_path / "scaled_pac2002.tir"), True))
    assert p.format == "PAC2002"
    v = p.values
    res = mf.evaluate_array(mf.Coefficients(p, use_mode=4), d["in_Fz_N"], d["in_kappa"],
                            d["in_alpha_rad"], d["in_gamma_rad"], d["in_Vx_mps"])
    fz0p = v["FNOMIN"] * v["LFZO"]
    dfz = (d["Fz"] - fz0p) / fz0p

    def arm(fz0):
        return (v["UNLOADED_RADIUS"] * (v["SSZ1"] + v["SSZ2"] * d["Fy"] / fz0
                                        + (v["SSZ3"] + v["SSZ4"] * dfz) * d["gamma"]) * v["LS"])
    ok = np.abs(d["t"]) > 1e-3
    fy_prime = (d["Mzr"] + arm(v["FNOMIN"]) * d["Fx"] - d["Mz"])[ok] / d["t"][ok]
    mz_book = (-(d["t"][ok] / v["LFZO"]) * fy_prime + d["Mzr"][ok]
               + arm(fz0p)[ok] * d["Fx"][ok])
    assert ok.sum() > 1000
    np.testing.assert_allclose(res.t, d["t"] / v["LFZO"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(res.mz[ok], mz_book, rtol=1e-9, atol=1e-6)
    # the two file formats really differ here (the size of the decision, README)
    assert np.abs(res.mz - d["Mz"]).max() > 5.0
    for ours, theirs in (("fx", "Fx"), ("fy", "Fy"), ("mx", "Mx"), ("my", "My")):
        assert np.abs(getattr(res, ours) - d[theirs]).max() <= TOL


def test_readme_point_of_the_lfzo_decision(tmp_path):
    """The point the README quotes (Fz 10 kN, kappa 0, alpha -6 deg, gamma 3 deg): the
    MF-Tyre form gives MFeval's -177.74 N m, the same numbers as a PAC2002 file give the
    book's -203.80 N m (trail 0.034804 m against 0.029583 m = 0.85 x 0.034804)."""
    d = load_oracle("MagicFormula52_scaled_useMode111.csv.gz")
    row = d[(d["in_Fz_N"] == 10000) & (d["in_alpha_deg"] == -6) & (d["in_gamma_deg"] == 3)
            & (d["in_kappa"] == 0.0)]
    assert len(row) == 1
    src = shared_path("oracle", "mfeval", "MagicFormula52_scaled.tir")
    args = (10000.0, 0.0, math.radians(-6), math.radians(3), 16.6)
    r = mf.evaluate(mf.Coefficients(tire_properties.load(src), use_mode=4), *args)
    assert r.mz == pytest.approx(row["Mz"][0], abs=1e-6)
    assert r.mz == pytest.approx(-177.7416, abs=1e-4) and r.t == pytest.approx(0.029583, abs=1e-6)
    pac = tire_properties.load(_with_format(src, str(tmp_path / "pac.tir"), True))
    r = mf.evaluate(mf.Coefficients(pac, use_mode=4), *args)
    assert r.mz == pytest.approx(-203.8028, abs=1e-4) and r.t == pytest.approx(0.034804, abs=1e-6)


def test_inflpres_is_the_operating_pressure_not_the_reference():
    """The MF 6.1 file says it: INFLPRES is the pressure to modify, NOMPRES the reference
    that is never modified. So a file with INFLPRES = 330 kPa evaluated without a pressure
    gives MFeval's rows at P = 330 kPa, and with the pressure given, INFLPRES has no effect."""
    d = load_oracle("MagicFormula61_Parameters_pressure_useMode111.csv.gz")
    p = tire_properties.load(shared_path("tir", "MagicFormula61_Parameters.tir"))
    assert p.values["INFLPRES"] == p.values["NOMPRES"] == 260000.0
    c = mf.Coefficients(p.with_values(INFLPRES=330000.0), use_mode=4)
    at = d[d["in_P_Pa"] == 330000.0]
    res = mf.evaluate_array(c, at["in_Fz_N"], at["in_kappa"], at["in_alpha_rad"],
                            at["in_gamma_rad"], at["in_Vx_mps"], omega=at["in_omega_radps"])
    given = mf.evaluate_array(c, d["in_Fz_N"], d["in_kappa"], d["in_alpha_rad"],
                              d["in_gamma_rad"], d["in_Vx_mps"], omega=d["in_omega_radps"],
                              pressure=d["in_P_Pa"])
    for ours, theirs in CHANNELS:
        assert np.abs(getattr(res, ours) - at[theirs]).max() <= TOL, ours
        assert np.abs(getattr(given, ours) - d[theirs]).max() <= TOL, ours
