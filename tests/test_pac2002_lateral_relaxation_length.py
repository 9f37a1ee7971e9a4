"""The lateral relaxation length of a PAC2002 file with LFZO != 1, by hand (report eq. 27).

Report eq. 27 (Madsen 2014, the PAC2002 form Adams uses): sigma_alpha = PTY1 sin(2 atan(Fz /
(PTY2 F'z0))) (1 - PKY3 |gamma LGAY|) R0 LSGAL, F'z0 = FNOMIN LFZO, the load limited to
FZMIN..FZMAX. No further LFZO factor for a PAC2002 file (the MF-Tyre files' extra LFZO, as
TNO's manual and MFeval, is pinned by the scaled grid in test_transient_scaled_and_contact);
the real files with LFZO != 1 are PAC2002 files (HMMWV 0.58, Sedan 0.81).
"""
import math

import pytest

from tire_model import relaxation, tire_properties
from tire_model.coefficients import Coefficients

from .conftest import shared_path


@pytest.mark.parametrize("name", ["HMMWV_Pac02Tire.tir", "Sedan_Pac02Tire.tir"])
@pytest.mark.parametrize("load", [0.5, 1.0, 1.6])
@pytest.mark.parametrize("gamma", [0.0, math.radians(4.0)])
def test_pac2002_sigma_alpha_by_hand(name, load, gamma):
    p = tire_properties.load(shared_path("tir", name))
    v = p.values
    assert p.format == "PAC2002" and v["LFZO"] < 0.9
    fz = load * v["FNOMIN"]
    fz0p = v["FNOMIN"] * v["LFZO"]
    sigma = (v["PTY1"] * math.sin(2.0 * math.atan(fz / (v["PTY2"] * fz0p)))
             * (1.0 - v["PKY3"] * abs(gamma * v["LGAY"])) * v["UNLOADED_RADIUS"] * v["LSGAL"])
    got = relaxation.relaxation_lengths(Coefficients(p), fz, gamma, form="pac2002")[1]
    assert got == pytest.approx(sigma, rel=1e-12)
