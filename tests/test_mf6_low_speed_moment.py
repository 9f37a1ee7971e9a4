"""MF 6.x aligning moment at low speed: 4.E71 with F'y of 4.E74.

F'y is the lateral force "at gamma = 0" ([P] 4.E74, G_yk F_y0 with the camber terms removed).
At gamma = 0 and kappa = 0 it is the lateral force itself, so with the moment arm s = 0 (the
MF 6.1 file's SSZ1..4 are 0) Mz = -t Fy + M_zr holds exactly, also below VXLOW, where the
offsets, t and M_zr fade with 0.5 (1 - cos(pi Vx / VXLOW)) (MFeval's low-speed rule, see
../shared/oracle/README.md): Fy and F'y must fade alike.
"""
import math

import pytest

from tire_model import magic_formula as mf, tire_properties

from .conftest import shared_path


@pytest.mark.parametrize("vx_over_vxlow", [0.2, 0.5, 0.8, 1.5])
def test_mz_is_minus_trail_times_fy_plus_mzr_at_zero_camber(vx_over_vxlow):
    p = tire_properties.load(shared_path("tir", "MagicFormula61_Parameters.tir"))
    v = p.values
    assert all(v[k] == 0.0 for k in ("SSZ1", "SSZ2", "SSZ3", "SSZ4"))
    c = mf.Coefficients(p, use_mode=4)
    vx = vx_over_vxlow * v["VXLOW"]
    for alpha_deg in (-8.0, -3.0, 0.0, 3.0, 8.0):
        r = mf.evaluate(c, 5000.0, 0.0, math.radians(alpha_deg), 0.0, vx)
        assert abs(r.fy) > 1.0
        assert r.mz == pytest.approx(-r.t * r.fy + r.mzr, rel=1e-12, abs=1e-9), alpha_deg
