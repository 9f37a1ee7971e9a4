"""Steady-state MF 5.2 against the independent MFeval 4.3.1 grid (../shared/oracle).

Referee: MFeval run by a third party on MagicFormula52_Parameters.tir with useMode 111
(limits on, alpha not tan(alpha), combined slip, no turn slip); 12,710 points.
"""
import numpy as np
import pytest

from tire_model import magic_formula as mf, parameters

from .conftest import load_oracle, shared_path

TOL = 1e-6  # N, N m (issue 2)
CHANNELS = [("fx", "Fx"), ("fy", "Fy"), ("mx", "Mx"), ("my", "My"), ("mz", "Mz")]
INTERMEDIATES = [("t", "t", 1e-12), ("mzr", "Mzr", 1e-9), ("kya", "Kya", 1e-6),
                 ("kxk", "Kxk", 1e-6), ("mux", "mux", 1e-12), ("muy", "muy", 1e-12),
                 ("re", "Re", 1e-12)]


@pytest.fixture(scope="module")
def oracle():
    d = load_oracle("MagicFormula52_Parameters_useMode111.csv.gz")
    p = parameters.load(shared_path("tir", "MagicFormula52_Parameters.tir"))
    c = mf.Coefficients(p, use_mode=4)  # useMode 111: combined force/moment
    res = mf.evaluate_array(c, d["in_Fz_N"], d["in_kappa"], d["in_alpha_rad"],
                            d["in_gamma_rad"], d["in_Vx_mps"])
    return d, res, c


@pytest.mark.parametrize("ours,theirs", CHANNELS)
def test_forces_and_moments_match_oracle(oracle, ours, theirs):
    d, res, _ = oracle
    err = np.abs(getattr(res, ours) - d[theirs])
    i = int(np.argmax(err))
    print(f"{ours}: max |error| {err[i]:.3e} over {len(err)} points (row {i})")
    assert len(err) == 12710
    assert err[i] <= TOL, (f"{ours} row {i}: ours {getattr(res, ours)[i]!r}, "
                           f"MFeval {d[theirs][i]!r}")


@pytest.mark.parametrize("ours,theirs,tol", INTERMEDIATES)
def test_intermediates_match_oracle(oracle, ours, theirs, tol):
    d, res, _ = oracle
    err = np.abs(getattr(res, ours) - d[theirs])
    assert err.max() <= tol * max(1.0, np.abs(d[theirs]).max()), f"{ours}: {err.max():.3e}"


def test_scalar_path_equals_array_path(oracle):
    d, res, c = oracle
    for i in range(0, len(d), 97):
        r = mf.evaluate(c, d["in_Fz_N"][i], d["in_kappa"][i], d["in_alpha_rad"][i],
                        d["in_gamma_rad"][i], d["in_Vx_mps"][i])
        for ch, _ in CHANNELS:
            assert getattr(r, ch) == pytest.approx(getattr(res, ch)[i], rel=1e-13, abs=1e-10)
