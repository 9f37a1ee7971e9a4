"""Loads above FZMAX, against the MFeval grids and MFeval's rule for them.

No grid point lies above a file's FZMAX, so the rule is checked by lowering FZMAX instead:
with FZMAX' = F1 below a grid load F2, MFeval (Solver.m of MFeval 4.x, read via the search
tool: parseInputs limits Fz to FZMAX, calculateMy starts from the unlimited ``uFz``) gives
at F2:

- Fx, Fy, Mx, Mz: the values at F1 (every one of them takes the limited load), i.e. the
  grid's own row at F1 with the same kappa, alpha, gamma;
- My: the rolling resistance of the unlimited load with the (limited) Fx: MF 5.2
  My = -R0 Fz LMY (QSY1 + QSY2 Fx / Fz0 + ...), a factor F2 / F1 on the grid's My at F1;
  MF 6.1 (A48, QSY5 = QSY6 = 0 in that file) My ~ (Fz / Fz0)^QSY7: a factor
  (F2 / F1)^QSY7.

Every expected value below is the grid's own (MFeval's) value at F1 transformed by that rule.
"""
import functools

import numpy as np
import pytest

from tire_model import magic_formula as mf, tire_properties

from .conftest import load_oracle, my_load_factor, shared_path

TOL = 1e-6   # N, N m: as the grids themselves (issue 11)
F1, F2 = 8000.0, 10000.0   # the lowered FZMAX and a grid load above it

GRIDS = {
    "MF5.2": ("MagicFormula52_Parameters_useMode111.csv.gz",
              ("tir", "MagicFormula52_Parameters.tir")),
    "MF5.2 scaled": ("MagicFormula52_scaled_useMode111.csv.gz",
                     ("oracle", "mfeval", "MagicFormula52_scaled.tir")),
    "MF6.1": ("MagicFormula61_Parameters_useMode111.csv.gz",
              ("tir", "MagicFormula61_Parameters.tir")),
}


@functools.lru_cache(maxsize=None)
def _rows(name):
    """(grid rows at F1, our results at F2 with FZMAX' = F1, the tyre's values)."""
    grid, tir = GRIDS[name]
    d = load_oracle(grid)
    at1, at2 = d[d["in_Fz_N"] == F1], d[d["in_Fz_N"] == F2]
    assert len(at1) == len(at2) > 100, f"{name}: the grid lacks load level {F1} or {F2} N"
    for col in ("in_kappa", "in_alpha_rad", "in_gamma_rad", "in_Vx_mps"):
        np.testing.assert_array_equal(at1[col], at2[col])      # the same points, row by row
    p = tire_properties.load(shared_path(*tir))
    assert p.values["FZMIN"] < F1 < F2 <= p.values["FZMAX"]
    lowered = p.with_values(FZMAX=F1)
    c = mf.Coefficients(lowered, use_mode=4)       # useMode 111: combined force/moment
    res = mf.evaluate_array(c, at2["in_Fz_N"], at2["in_kappa"], at2["in_alpha_rad"],
                            at2["in_gamma_rad"], at2["in_Vx_mps"])
    return at1, res, lowered.values


def _worst(name, what, ours, expected):
    err = np.abs(ours - expected)
    i = int(np.argmax(err))
    print(f"{name} {what} above FZMAX: max |error| {err[i]:.3e} over {len(err)} points")
    assert err[i] <= TOL, f"{name} {what} row {i}: ours {ours[i]!r}, MFeval's rule {expected[i]!r}"


@pytest.mark.parametrize("name", sorted(GRIDS))
@pytest.mark.parametrize("ours,theirs", [("fx", "Fx"), ("fy", "Fy"), ("mx", "Mx"),
                                         ("mz", "Mz")])
def test_forces_and_moments_take_the_load_limited_to_fzmax(name, ours, theirs):
    at1, res, _ = _rows(name)
    _worst(name, theirs, getattr(res, ours), at1[theirs])
    assert np.all(res.flags & mf.FLAGS["fz_above_max"])


@pytest.mark.parametrize("name", sorted(GRIDS))
def test_rolling_resistance_takes_the_unlimited_load(name):
    at1, res, v = _rows(name)
    expected = my_load_factor(name, v, F2 / F1) * at1["My"]
    assert np.abs(expected - at1["My"]).max() > 1.0     # the rule matters at these points
    _worst(name, "My", res.my, expected)
