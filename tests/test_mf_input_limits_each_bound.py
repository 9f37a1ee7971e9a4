"""Every input limit of the Magic Formula, at both ends, on its own bound, with its own flag.

README "Limits" and magic_formula's docstring: with limits on, inputs are saturated to the
file's FZMIN..FZMAX (Fz above FZMAX), KPUMIN..KPUMAX, ALPMIN..ALPMAX, CAMMIN..CAMMAX and (MF
6.x) PRESMIN..PRESMAX, and the flag bit of each input says it was limited; an input inside
its range, or exactly at a bound, is used as is and not flagged. The ranges are made
asymmetric and distinct here (a copy of the oracle tyre with changed bounds) so that a limit
applied with the wrong bound (KPUMAX for KPUMIN, ALPMAX for CAMMAX, -MAX for MIN) shows.
Speeds below VXLOW (and only those, either direction) set the low_speed bit.
"""
import math

import pytest

from tire_model import magic_formula as mf, tire_properties
from tire_model.coefficients import Coefficients

from .conftest import shared_path

V = 16.6
BOUNDS = dict(KPUMIN=-0.7, KPUMAX=0.9, ALPMIN=-0.3, ALPMAX=0.4, CAMMIN=-0.05, CAMMAX=0.08,
              FZMIN=900.0, FZMAX=9000.0)
FILES = {"MF5.2": "MagicFormula52_Parameters.tir", "MF6.1": "MagicFormula61_Parameters.tir"}
FLAG = {"kappa": mf.KAPPA_LIMITED, "alpha": mf.ALPHA_LIMITED, "gamma": mf.GAMMA_LIMITED}
BOUND_OF = {("kappa", -1): "KPUMIN", ("kappa", 1): "KPUMAX", ("alpha", -1): "ALPMIN",
            ("alpha", 1): "ALPMAX", ("gamma", -1): "CAMMIN", ("gamma", 1): "CAMMAX"}


@pytest.fixture(scope="module", params=list(FILES))
def tyre(request):
    p = tire_properties.load(shared_path("tir", FILES[request.param]))
    changes = dict(BOUNDS)
    if p.format.startswith("MF6"):
        changes.update(PRESMIN=210000.0, PRESMAX=350000.0)
    return Coefficients(p.with_values(**changes))


BASE = dict(fz=5000.0, kappa=0.05, alpha=0.02, gamma=0.01)


def _eval(c, side=1, vx=V, **kw):
    x = {**BASE, **kw}
    return mf.evaluate(c.replace() if side == 1 else Coefficients(c.params, side=side),
                       x["fz"], x["kappa"], x["alpha"], x["gamma"], vx, **(
                           {"pressure": x["pressure"]} if "pressure" in x else {}))


@pytest.mark.parametrize("var", ["kappa", "alpha", "gamma"])
@pytest.mark.parametrize("end", [-1, 1])
def test_slip_and_camber_saturate_to_their_own_bound(tyre, var, end):
    bound = BOUNDS[BOUND_OF[var, end]]
    beyond = _eval(tyre, **{var: bound + end * 0.2})
    at = _eval(tyre, **{var: bound})
    inside = _eval(tyre, **{var: bound - end * 1e-3})
    assert getattr(beyond, var) == bound and getattr(at, var) == bound
    assert beyond.flags == FLAG[var], (beyond.flags, var)
    assert at.flags == 0 and inside.flags == 0
    for f in ("fx", "fy", "mx", "my", "mz"):
        assert getattr(beyond, f) == getattr(at, f), f
    assert getattr(inside, var) == bound - end * 1e-3
    assert inside.fx != at.fx or inside.fy != at.fy


@pytest.mark.parametrize("var", ["alpha", "gamma"])
@pytest.mark.parametrize("end", [-1, 1])
def test_mirrored_tyre_takes_the_mirrored_bound(tyre, var, end):
    """The mirrored tyre (side -1) at y -> -y: its alpha, gamma beyond a bound act as the
    fitted tyre's beyond the opposite bound; the reported input is in the caller's frame."""
    bound = BOUNDS[BOUND_OF[var, end]]
    mirrored = _eval(tyre, side=-1, **{var: -(bound + end * 0.2)})
    assert getattr(mirrored, var) == -bound
    assert mirrored.flags == FLAG[var]


def test_load_above_fzmax_is_limited_and_flagged(tyre):
    above, at = _eval(tyre, fz=BOUNDS["FZMAX"] * 1.3), _eval(tyre, fz=BOUNDS["FZMAX"])
    assert above.fz == BOUNDS["FZMAX"] and at.fz == BOUNDS["FZMAX"]
    assert above.flags == mf.FZ_ABOVE_MAX and at.flags == 0
    assert above.fx == at.fx and above.fy == at.fy and above.mz == at.mz


def test_load_below_fzmin_is_flagged_not_raised(tyre):
    """Below FZMIN the load is not raised to FZMIN (forces scale with the load there); it is
    flagged fz_below_min; at FZMIN exactly it is not."""
    below, at = _eval(tyre, fz=BOUNDS["FZMIN"] * 0.5), _eval(tyre, fz=BOUNDS["FZMIN"])
    assert below.fz == BOUNDS["FZMIN"] * 0.5
    assert below.flags == mf.FZ_BELOW_MIN and at.flags == 0


@pytest.mark.parametrize("vx,slow", [(0.5, True), (-0.5, True), (0.999, True), (1.0, False),
                                     (-1.0, False), (-16.6, False)])
def test_low_speed_flag_below_vxlow_either_way(tyre, vx, slow):
    assert tyre.VXLOW == 1.0
    r = _eval(tyre, vx=vx)
    assert bool(r.flags & mf.LOW_SPEED) == slow
    assert r.flags & ~mf.LOW_SPEED == 0


@pytest.mark.parametrize("end", [-1, 1])
def test_pressure_saturates_to_its_own_bound(tyre, end):
    if not tyre.MF6:
        pytest.skip("inflation pressure is an MF 6.x input")
    bound = tyre.PRESMIN if end < 0 else tyre.PRESMAX
    beyond = _eval(tyre, pressure=bound + end * 40000.0)
    at = _eval(tyre, pressure=bound)
    inside = _eval(tyre, pressure=bound - end * 5000.0)
    assert beyond.flags == mf.PRESSURE_LIMITED and at.flags == 0 and inside.flags == 0
    for f in ("fx", "fy", "mx", "my", "mz", "kxk", "kya"):
        assert getattr(beyond, f) == getattr(at, f), f
    assert inside.kya != at.kya
