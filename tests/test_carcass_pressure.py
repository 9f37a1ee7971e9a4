"""Carcass stiffness and relaxation lengths of an MF 6.1 file away from its nominal pressure.

Referee: MFeval's pressure grid (../shared/oracle/mfeval, P = PRESMIN .. PRESMAX given as an
input), whose columns Cx, Cy are LONGITUDINAL / LATERAL_STIFFNESS (1 + PCFX1 dfz + PCFX2
dfz^2)(1 + PCFX3 dpi), likewise with PCFY, and sigmax = K_xk / Cx, sigmay = |K_ya| / Cy
(report eq. 28-29). The file's PCFX3 (0.218) and PCFY3 (0.697) differ, so each direction's
pressure term is seen on its own. The Tire at that pressure must use the same lengths.
"""

import numpy as np
import pytest

from tire_model import magic_formula as mf, relaxation
from tire_model.transient import Tire


def test_pressure_terms_of_the_carcass_differ_in_this_file(p61):
    assert abs(p61.values["PCFX3"] - p61.values["PCFY3"]) > 0.1


@pytest.mark.parametrize("pressure", [200000.0, 330000.0, 400000.0])
def test_carcass_stiffness_and_relaxation_lengths_at_pressure(grid61_pressure, p61, pressure):
    g = grid61_pressure
    at = g[(g["in_P_Pa"] == pressure) & (g["in_kappa"] == 0.0) & (g["in_alpha_deg"] == 0.0)]
    assert len(at) == 6                                   # 3 loads x 2 cambers
    c = mf.Coefficients(p61)
    dpi = (pressure - p61.values["NOMPRES"]) / p61.values["NOMPRES"]
    assert dpi != 0.0
    tire = Tire(p61, pressure=pressure)
    for row in at:
        fz, gamma = row["in_Fz_N"], row["in_gamma_rad"]
        cfx, cfy = relaxation.carcass_stiffness(c, fz, dpi)
        assert cfx == pytest.approx(row["Cx"], rel=1e-12)
        assert cfy == pytest.approx(row["Cy"], rel=1e-12)
        sk, sa = relaxation.relaxation_lengths(c, fz, gamma, dpi=dpi)
        assert sk == pytest.approx(row["sigmax"], rel=1e-12)
        assert sa == pytest.approx(row["sigmay"], rel=1e-12)
        np.testing.assert_allclose(tire.sigmas(fz, gamma), (row["sigmax"], row["sigmay"]),
                                   rtol=1e-12)
    assert tire.dpi == pytest.approx(dpi, rel=1e-15)
