"""Terms no oracle grid exercises (their coefficients are 0 in every file we have), checked by
hand from the equation of the source with the coefficients set in the test."""
import math

import pytest

from tire_model import magic_formula as mf, tire_properties

from .conftest import shared_path


def test_mf61_rolling_resistance_camber_terms():
    """MF 6.1 My (Pacejka 4.E70, MF 6.1 paper A48): the camber part adds
    -R0 Fz0 LMY (QSY5 + QSY6 Fz/Fz0) gamma^2 (Fz/Fz0)^QSY7 (P/P0)^QSY8, even in gamma."""
    p = tire_properties.load(shared_path("tir", "MagicFormula61_Parameters.tir"))
    p = p.with_values(QSY5=0.01, QSY6=0.02)
    v = p.values
    c = mf.Coefficients(p, use_mode=4)
    fz, g, press = 6000.0, 4 * math.pi / 180, 300000.0
    base = mf.evaluate(c, fz, 0.0, 0.0, 0.0, 16.6, pressure=press).my
    fz0 = v["FNOMIN"]
    for gamma in (g, -g):
        my = mf.evaluate(c, fz, 0.0, 0.0, gamma, 16.6, pressure=press).my
        extra = (-v["UNLOADED_RADIUS"] * fz0 * v["LMY"] * (v["QSY5"] + v["QSY6"] * fz / fz0)
                 * gamma ** 2 * (fz / fz0) ** v["QSY7"] * (press / v["NOMPRES"]) ** v["QSY8"])
        assert my - base == pytest.approx(extra, rel=1e-9)
