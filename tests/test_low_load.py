"""Moments below FZMIN, against the MFeval grids and MFeval's documented low-load rule.

No grid point lies below a file's FZMIN, so the rule is checked by raising FZMIN instead:
with FZMIN' = F2 above a grid load F1, MFeval (Solver.m of MFeval 4.x, "empirically
discovered" to match TNO MF-Tyre, read via the search tool) changes only these moments at F1:

- Mz: the peak trail D_t (4.E42 / A60) and the residual-torque peak D_r (4.E47) take the load
  limited to Fz >= FZMIN (``Fz_lowLimit``); dfz, the forces and the shapes keep the actual
  Fz. Mz = -t F'y + M_zr + s Fx is linear in (D_t, D_r) jointly, so at F1 the first two terms
  scale by F2 / F1 and s Fx (A56: s = R0 (SSZ1 + SSZ2 Fy / FNOMIN + (SSZ3 + SSZ4 dfz) gamma) LS)
  stays;
- Mx: Fz is replaced by Fz (Fz / FZMIN)^2 throughout the overturning couple; with the MF 5.2
  file's QSX1..QSX3 only, that is a factor (F1 / F2)^2;
- My: Fz is replaced by Fz (Fz / FZMIN): a factor F1 / F2 for MF 5.2 (My proportional to Fz),
  (F1 / F2)^QSY7 for MF 6.1 (QSY5 = QSY6 = 0 in that file: My ~ (Fz / Fz0)^QSY7).

Forces do not depend on FZMIN (MFeval does not raise Fz to FZMIN for them). Every expected
value below is the grid's own (MFeval's) value at F1 transformed by that rule.
"""
import functools

import numpy as np
import pytest

from tire_model import magic_formula as mf, tire_properties

from .conftest import load_oracle, my_load_factor, shared_path

TOL = 1e-6   # N, N m: as the grids themselves (issue 11)
F1, F2 = 2000.0, 4000.0   # a grid load and the raised FZMIN above it

# grid -> tir path parts, extra inputs given to MFeval
GRIDS = {
    "MF5.2": ("MagicFormula52_Parameters_useMode111.csv.gz",
              ("tir", "MagicFormula52_Parameters.tir"), False),
    "MF5.2 scaled": ("MagicFormula52_scaled_useMode111.csv.gz",
                     ("oracle", "mfeval", "MagicFormula52_scaled.tir"), False),
    "MF6.1": ("MagicFormula61_Parameters_useMode111.csv.gz",
              ("tir", "MagicFormula61_Parameters.tir"), False),
    "MF6.1 pressure": ("MagicFormula61_Parameters_pressure_useMode111.csv.gz",
                       ("tir", "MagicFormula61_Parameters.tir"), True),
}


@functools.lru_cache(maxsize=None)
def _rows_at_f1(name):
    grid, tir, given = GRIDS[name]
    d = load_oracle(grid)
    d = d[d["in_Fz_N"] == F1]
    assert len(d) > 100, f"{name}: the grid has no load level {F1} N"
    p = tire_properties.load(shared_path(*tir))
    assert p.values["FZMIN"] <= F1 < F2 < p.values["FZMAX"]
    raised = p.with_values(FZMIN=F2)
    c = mf.Coefficients(raised, use_mode=4)        # useMode 111: combined force/moment
    extra = dict(omega=d["in_omega_radps"], pressure=d["in_P_Pa"]) if given else {}
    res = mf.evaluate_array(c, d["in_Fz_N"], d["in_kappa"], d["in_alpha_rad"],
                            d["in_gamma_rad"], d["in_Vx_mps"], **extra)
    return d, res, raised.values


@pytest.fixture(scope="module", params=sorted(GRIDS))
def low(request):
    return (request.param,) + _rows_at_f1(request.param)


def _worst(name, what, ours, expected):
    err = np.abs(ours - expected)
    i = int(np.argmax(err))
    print(f"{name} {what} below FZMIN: max |error| {err[i]:.3e} N m over {len(err)} points")
    assert err[i] <= TOL, f"{name} {what} row {i}: ours {ours[i]!r}, MFeval's rule {expected[i]!r}"


def test_forces_do_not_depend_on_fzmin(low):
    name, d, res, _ = low
    _worst(name, "Fx", res.fx, d["Fx"])
    _worst(name, "Fy", res.fy, d["Fy"])


def test_aligning_moment_uses_the_load_limited_to_fzmin(low):
    name, d, res, v = low
    fz0p = v["FNOMIN"] * v["LFZO"]
    dfz = (d["in_Fz_N"] - fz0p) / fz0p
    s = (v["UNLOADED_RADIUS"] * (v["SSZ1"] + v["SSZ2"] * d["Fy"] / v["FNOMIN"]
                                 + (v["SSZ3"] + v["SSZ4"] * dfz) * d["in_gamma_rad"]) * v["LS"])
    arm = s * d["Fx"]
    expected = (F2 / F1) * (d["Mz"] - arm) + arm
    assert np.abs(expected - d["Mz"]).max() > 1.0      # the rule matters at these points
    _worst(name, "Mz", res.mz, expected)


@pytest.mark.parametrize("name", ["MF5.2", "MF5.2 scaled"])   # MF 6.1: QSX4.. put Fz inside
def test_overturning_moment_reduced_below_fzmin(name):
    d, res, v = _rows_at_f1(name)
    assert not any(v.get(f"QSX{i}", 0.0) for i in range(4, 15))    # Mx ~ Fz: a plain factor
    expected = (F1 / F2) ** 2 * d["Mx"]
    assert np.abs(expected - d["Mx"]).max() > 1.0
    _worst(name, "Mx", res.mx, expected)


def test_rolling_resistance_reduced_below_fzmin(low):
    name, d, res, v = low
    expected = my_load_factor(name, v, F1 / F2) * d["My"]
    assert np.abs(expected - d["My"]).max() > 1.0
    _worst(name, "My", res.my, expected)


def test_overturning_moment_is_cubic_in_load_below_fzmin():
    """The same rule at loads between the grid's: with only the camber couple (QSX2),
    Mx = -R0 Fz LMX QSX2 gamma above FZMIN and Fz (Fz / FZMIN)^2 in its place below, so
    Mx / Fz^3 is constant below FZMIN, Mx / Fz above, and Mx is continuous at FZMIN."""
    p = tire_properties.load(shared_path("tir", "MagicFormula52_Parameters.tir"))
    p = p.with_values(FZMIN=1000.0, QSX1=0.0, QSX3=0.0)
    v = p.values
    c = mf.Coefficients(p, use_mode=4)
    gamma = 0.05
    for fz in (100.0, 400.0, 999.0, 1000.0, 1500.0, 3000.0):
        mx = mf.evaluate(c, fz, 0.0, 0.0, gamma, 16.6).mx
        fz_used = fz * min(fz / v["FZMIN"], 1.0) ** 2
        expected = -v["UNLOADED_RADIUS"] * fz_used * v["LMX"] * v["QSX2"] * gamma
        assert mx == pytest.approx(expected, rel=1e-12), fz
