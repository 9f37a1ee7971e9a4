"""Driving backwards: each offset's behaviour as a physical statement (README "Driving backwards").

Independent truths used here, none of them the implementation's own formulas:

- a driven wheel pushes the way it spins, a braked one against it (Fx follows kappa,
  report eq. 1 with |V_x|);
- a fixed steer angle of the tyre (ply steer) seen from a reversed direction of travel is the
  mirror image of the forward case: with only that offset, Fy(alpha, -V) = -Fy(-alpha, +V);
- camber thrust comes from the lean of the contact path and the conicity force from the cone
  of the tyre: neither changes with the direction of travel, Fy(-V) = Fy(+V);
- the offsets of Fx oppose the travel like a drag: Fx(kappa, -V) = -Fx(-kappa, +V);
- the side force opposes the sideways sliding and the aligning moment turns the wheel
  towards its direction of travel, forwards and backwards.
"""
import math

import pytest

from tire_model import kinematics as K, magic_formula as mf, tire_properties
from tire_model.transient import Tire

from .conftest import shared_path

DEG = math.pi / 180.0
V = 16.6
FILES = ["MagicFormula52_Parameters.tir", "MagicFormula61_Parameters.tir"]
# every zero-slip offset of Fy, Fx and Mz and the asymmetries of the curves (PEX4, PEY3..)
FY_OFFSETS = ("PHY1", "PHY2", "PHY3", "PVY1", "PVY2", "PVY3", "PVY4", "PKY6", "PKY7", "PEY3",
              "PEY4", "RHY1", "RHY2", "RVY1", "RVY2", "RVY3")
FX_OFFSETS = ("PHX1", "PHX2", "PVX1", "PVX2", "PEX4", "RHX1")
MZ_OFFSETS = ("QHZ1", "QHZ2", "QHZ3", "QHZ4", "QDZ6", "QDZ7", "QDZ8", "QDZ9", "QDZ10", "QDZ11",
              "QBZ4", "QDZ3", "QEZ4", "QEZ5", "SSZ1", "SSZ3")


def _tire(name, keep=(), **set_values):
    """The file with every offset zeroed except ``keep``, plus ``set_values``."""
    p = tire_properties.load(shared_path("tir", name))
    zero = {k: 0.0 for k in FY_OFFSETS + FX_OFFSETS + MZ_OFFSETS
            if k in p.values and k not in keep}
    zero.update(set_values)
    return mf.Coefficients(p.with_values(**zero), use_mode=4)


@pytest.mark.parametrize("name", FILES)
def test_camber_thrust_keeps_its_sign_when_reversing(name):
    c = _tire(name, keep=("PHY3", "PVY3", "PVY4", "PKY6", "PKY7", "PEY4"))
    for fz in (3000.0, 8000.0):
        fwd = mf.evaluate(c, fz, 0.0, 0.0, 3 * DEG, V).fy
        back = mf.evaluate(c, fz, 0.0, 0.0, 3 * DEG, -V).fy
        assert abs(fwd) > 10.0
        assert back == pytest.approx(fwd, rel=1e-12)


@pytest.mark.parametrize("name", FILES)
def test_conicity_force_keeps_its_sign_when_reversing(name):
    c = _tire(name, keep=("PVY1", "PVY2"), PVY1=0.02)
    fwd = mf.evaluate(c, 5000.0, 0.0, 0.0, 0.0, V).fy
    back = mf.evaluate(c, 5000.0, 0.0, 0.0, 0.0, -V).fy
    assert abs(fwd) > 50.0
    assert back == pytest.approx(fwd, rel=1e-12)


@pytest.mark.parametrize("name", FILES)
def test_ply_steer_acts_like_a_steer_angle(name):
    c = _tire(name, keep=("PHY1", "PHY2"), PHY1=0.004)
    assert abs(mf.evaluate(c, 5000.0, 0.0, 0.0, 0.0, V).fy) > 50.0
    for a in (-4 * DEG, 0.0, 1 * DEG, 6 * DEG):
        fwd = mf.evaluate(c, 5000.0, 0.0, -a, 0.0, V).fy
        back = mf.evaluate(c, 5000.0, 0.0, a, 0.0, -V).fy
        assert back == pytest.approx(-fwd, rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("name", FILES)
def test_fx_offsets_oppose_the_travel(name):
    """With the forward offsets of the file (PEX4 = 0 so that the curve itself is odd)."""
    p = tire_properties.load(shared_path("tir", name))
    c = mf.Coefficients(p.with_values(PEX4=0.0, PHX1=0.002, PVX1=0.03), use_mode=4)
    assert abs(mf.evaluate(c, 5000.0, 0.0, 0.0, 0.0, V).fx) > 50.0
    for kappa in (-0.2, -0.01, 0.0, 0.03, 0.5):
        fwd = mf.evaluate(c, 5000.0, -kappa, 0.0, 0.0, V).fx
        back = mf.evaluate(c, 5000.0, kappa, 0.0, 0.0, -V).fx
        assert back == pytest.approx(-fwd, rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("name", FILES)
def test_driven_wheel_pushes_the_way_it_spins(name):
    """Reversing at 5 m/s: spinning faster backwards than the travel (driven) pushes
    backwards, slower (braked) pushes forwards; the same through the transient Tire."""
    p = tire_properties.load(shared_path("tir", name))
    c = mf.Coefficients(p, use_mode=4)
    fz, vx = 4000.0, -5.0
    re = mf.effective_rolling_radius(c, fz, 0.0)
    for wheel_speed, sign in ((-5.5, -1.0), (-4.5, 1.0)):      # omega * Re [m/s]
        kappa, alpha = K.kinematic_slips(vx, 0.0, vx - wheel_speed)
        assert sign * kappa > 0.0
        assert sign * mf.evaluate(c, fz, kappa, alpha, 0.0, vx).fx > 1000.0
        tire = Tire(p)
        cs = K.ContactState(vx=vx, vy=0.0, omega=wheel_speed / re, gamma=0.0, yaw_rate=0.0,
                            fz=fz)
        for _ in range(300):
            out = tire.step(0.01, cs)
        assert sign * out.fx > 1000.0


@pytest.mark.parametrize("name", FILES)
@pytest.mark.parametrize("vx", [V, -V, 3.0, -3.0])
def test_side_force_opposes_sliding_and_moment_aligns_with_travel(name, vx):
    """V_y > 0: Fy < 0 whichever way the wheel rolls. The trail lies behind the contact
    centre in the direction of travel, so Mz > 0 forwards and Mz < 0 backwards."""
    p = tire_properties.load(shared_path("tir", name))
    c = mf.Coefficients(p, use_mode=4)
    vy = 0.08 * abs(vx)
    kappa, alpha = K.kinematic_slips(vx, vy, 0.0)
    r = mf.evaluate(c, 5000.0, kappa, alpha, 0.0, vx)
    assert r.fy < -1000.0
    assert math.copysign(1.0, vx) * r.mz > 10.0


@pytest.mark.parametrize("name", FILES)
def test_aligning_moment_of_a_symmetric_tyre_turns_with_travel(name):
    """Without offsets, reversing is the forward run seen from behind: Mz(alpha, -V) =
    -Mz(alpha, +V) and Fy unchanged (trail and residual torque turn with sgn(Vx))."""
    c = _tire(name)
    for a in (1 * DEG, 4 * DEG, -9 * DEG):
        fwd = mf.evaluate(c, 6000.0, 0.0, a, 0.0, V)
        back = mf.evaluate(c, 6000.0, 0.0, a, 0.0, -V)
        assert back.fy == pytest.approx(fwd.fy, rel=1e-12)
        assert back.mz == pytest.approx(-fwd.mz, rel=1e-9, abs=1e-9)
        assert abs(fwd.mz) > 1.0


@pytest.mark.parametrize("name", FILES)
@pytest.mark.parametrize("vx", [V, 0.5, -0.5, -V])
def test_rolling_resistance_opposes_the_rolling(name, vx):
    """My is negative rolling forwards (oracle README) and positive rolling backwards: the
    moment always opposes the spin, also at low speed."""
    c = mf.Coefficients(tire_properties.load(shared_path("tir", name)), use_mode=4)
    my = mf.evaluate(c, 5000.0, 0.0, 0.0, 0.0, vx).my
    assert math.copysign(1.0, vx) * my < -1.0
