"""Steady-state Magic Formula against the independent MFeval 4.3.1 grids (../shared/oracle).

Referee: MFeval run by a third party with useMode 111 (limits on, alpha not tan(alpha),
combined slip, no turn slip), 12,710 points per file: MF 5.2 (MagicFormula52_Parameters.tir)
and MF 6.1 (MagicFormula61_Parameters.tir, inflation pressure = the file's INFLPRES).
"""
import numpy as np
import pytest

from tire_model import magic_formula as mf, tire_properties, relaxation

from .conftest import load_oracle, shared_path

TOL = 1e-6  # N, N m (issues 2 and 6)
CHANNELS = [("fx", "Fx"), ("fy", "Fy"), ("mx", "Mx"), ("my", "My"), ("mz", "Mz")]
GRIDS = {"MF5.2": ("MagicFormula52_Parameters", 1e-12),
         "MF6.1": ("MagicFormula61_Parameters", 1e-6)}   # Re: see test_intermediates
INTERMEDIATES = [("t", "t", 1e-12), ("mzr", "Mzr", 1e-9), ("kya", "Kya", 1e-6),
                 ("kxk", "Kxk", 1e-6), ("mux", "mux", 1e-12), ("muy", "muy", 1e-12)]


@pytest.fixture(scope="module", params=sorted(GRIDS))
def oracle(request):
    name, _ = GRIDS[request.param]
    d = load_oracle(f"{name}_useMode111.csv.gz")
    p = tire_properties.load(shared_path("tir", f"{name}.tir"))
    c = mf.Coefficients(p, use_mode=4)  # useMode 111: combined force/moment
    res = mf.evaluate_array(c, d["in_Fz_N"], d["in_kappa"], d["in_alpha_rad"],
                            d["in_gamma_rad"], d["in_Vx_mps"])
    return request.param, d, res, c


@pytest.mark.parametrize("ours,theirs", CHANNELS)
def test_forces_and_moments_match_oracle(oracle, ours, theirs):
    version, d, res, _ = oracle
    err = np.abs(getattr(res, ours) - d[theirs])
    i = int(np.argmax(err))
    print(f"{version} {ours}: max |error| {err[i]:.3e} over {len(err)} points (row {i})")
    assert len(err) == 12710
    assert err[i] <= TOL, (f"{ours} row {i}: ours {getattr(res, ours)[i]!r}, "
                           f"MFeval {d[theirs][i]!r}")


@pytest.mark.parametrize("ours,theirs,tol", INTERMEDIATES)
def test_intermediates_match_oracle(oracle, ours, theirs, tol):
    _, d, res, _ = oracle
    err = np.abs(getattr(res, ours) - d[theirs])
    assert err.max() <= tol * max(1.0, np.abs(d[theirs]).max()), f"{ours}: {err.max():.3e}"


def test_rolling_radius(oracle):
    """R_e equation, checked at MFeval's own spin: MFeval reports R_e at its estimated omega
    (column omega), which is not the fixed point omega = (1 + kappa) V_x / R_e (at kappa = 1,
    MF 6.1: omega R_e = 33.196 m/s against 33.2). Given that omega, our equation gives its
    R_e to 1e-12 m. With the spin from kappa we solve the fixed point (Q_V1 != 0), which
    differs from MFeval's R_e by up to 2.4e-7 m for MF 6.1 and not at all for MF 5.2 (no
    speed term)."""
    version, d, res, c = oracle
    re_at_their_omega = mf.effective_rolling_radius_array(c, d["in_Fz_N"], d["omega"])
    assert np.abs(re_at_their_omega - d["Re"]).max() <= 1e-12
    assert np.abs(res.re - d["Re"]).max() <= GRIDS[version][1]


def test_scalar_path_equals_array_path(oracle):
    _, d, res, c = oracle
    for i in range(0, len(d), 97):
        r = mf.evaluate(c, d["in_Fz_N"][i], d["in_kappa"][i], d["in_alpha_rad"][i],
                        d["in_gamma_rad"][i], d["in_Vx_mps"][i])
        for ch, _ in CHANNELS:
            assert getattr(r, ch) == pytest.approx(getattr(res, ch)[i], rel=1e-13, abs=1e-10)


def test_mf61_relaxation_lengths_from_carcass_stiffness():
    """MF 6.x files have no PTX/PTY: sigma = slip stiffness / carcass stiffness (report eq.
    28-29) with the file's LONGITUDINAL/LATERAL_STIFFNESS and PCFX/PCFY terms."""
    d = load_oracle("MagicFormula61_Parameters_useMode111.csv.gz")[::211]
    c = mf.Coefficients(tire_properties.load(shared_path("tir", "MagicFormula61_Parameters.tir")))
    for row in d:
        cfx, cfy = relaxation.carcass_stiffness(c, row["in_Fz_N"])
        assert cfx == pytest.approx(row["Cx"], rel=1e-12)
        assert cfy == pytest.approx(row["Cy"], rel=1e-12)
        sk, sa = relaxation.relaxation_lengths(c, row["in_Fz_N"], row["in_gamma_rad"])
        assert sk == pytest.approx(row["sigmax"], rel=1e-12)
        assert sa == pytest.approx(row["sigmay"], rel=1e-12)
