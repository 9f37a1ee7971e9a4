"""The moment about the wheel centre when no pose is given (Tire.step without
``centre_to_contact``), for an MF 5.2 tyre with a prescribed load.

Then the wheel centre stands straight above the contact point C (ContactState: "straight down
by default") at the loaded radius R_l, where the file's linear vertical spring carries the
load: R_l = R0 - Fz / VERTICAL_STIFFNESS (README: MF 5.2 load from deflection uses
VERTICAL_STIFFNESS). MFeval's own loaded radius (its Rl column for this file) agrees to
6e-9 m, which the test checks first. The moment about the centre is then the law of moment
transfer, M_centre = M_C + r x F with r = (0, 0, -R_l) from the centre to C (contact axes,
z up), computed here with numpy's cross product.
"""
import numpy as np
import pytest

from tire_model.kinematics import ContactState
from tire_model.transient import Tire

from .conftest import load_oracle


def test_loaded_radius_of_the_linear_spring_is_mfevals(p52):
    d = load_oracle("MagicFormula52_Parameters_useMode111.csv.gz")
    v = p52.values
    rl = v["UNLOADED_RADIUS"] - d["in_Fz_N"] / v["VERTICAL_STIFFNESS"]
    assert np.abs(rl - d["Rl"]).max() < 6e-9


@pytest.mark.parametrize("fz", [2000.0, 6000.0, 10000.0])
def test_moment_about_the_centre_uses_the_loaded_radius(p52, fz):
    v = p52.values
    tire = Tire(p52)
    cs = ContactState(vx=16.6, vy=1.2, omega=0.93 * 16.6 / 0.31, gamma=0.04, yaw_rate=0.0,
                      fz=fz)                             # braking, cornering, camber
    for _ in range(200):
        out = tire.step(0.001, cs)
    r = np.array([0.0, 0.0, -(v["UNLOADED_RADIUS"] - fz / v["VERTICAL_STIFFNESS"])])
    expected = np.array(out.moment) + np.cross(r, out.force)
    assert abs(out.fx) > 500.0 and abs(out.fy) > 500.0    # both arms matter here
    np.testing.assert_allclose(out.moment_centre, expected, rtol=1e-12, atol=1e-9)
