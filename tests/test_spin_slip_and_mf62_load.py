"""Steady state of the spin-deflection ODE, and the MF 6.2 load from the penetration.

- Report eq. 17-18, 22: dv_phi/dt = |V_x| phi - |V_x| v_phi / sigma_alpha with
  phi' = v_phi / sigma_alpha, so for a constant input phi' settles at
  phi = -(yaw rate - (1 - eps_gamma) omega sin gamma) / V_x (eq. 17; eps_gamma = 0 without
  turn slip, phi' is then reported, not used). Eq. 25 does not touch this ODE: its
  sigma_alpha is eq. 27's, so under the nonlinear relaxation at a large slip angle (where
  eq. 25 shortens sigma_alpha of the lateral deflection) phi' still settles at phi, like
  gamma' at gamma; forwards and reversing.
- MF 6.2 without camber and with Fy = 0 carries the MF 6.1 load (its camber and lateral-force
  terms vanish there; test_mf6::test_mf62_vertical_model), and MF 6.1 is MFeval's: so a Tire
  on the MF 6.2 file at MFeval's loaded radius, spin and Fx (Fy = 0) carries what the MF 6.1
  Tire carries, the load measured from the same unloaded radius (README "Model").
"""
import math

import pytest

from tire_model import tire_properties
from tire_model.kinematics import ContactState
from tire_model.transient import Tire

from .conftest import shared_path

DEG = math.pi / 180.0


@pytest.mark.parametrize("vx", [16.6, -16.6])
@pytest.mark.parametrize("gamma_deg", [0.0, 4.0])
def test_spin_slip_settles_at_eq17_under_nonlinear_relaxation(p52, vx, gamma_deg):
    fz, alpha, yaw_rate = 4000.0, 10.0 * DEG, 0.4
    gamma = gamma_deg * DEG
    omega = vx / 0.31
    tire = Tire(p52, nonlinear=True)
    cs = ContactState(vx=vx, vy=abs(vx) * math.tan(alpha), omega=omega, gamma=gamma,
                      yaw_rate=yaw_rate, fz=fz)
    for _ in range(1500):                   # 3 s: > 40 time constants sigma_alpha0 / |V|
        out = tire.step(0.002, cs)
    assert out.sigma_alpha < 0.8 * tire.sigmas(fz, gamma)[1]      # eq. 25 is at work
    phi = -(yaw_rate - omega * math.sin(gamma)) / vx               # eq. 17, eps_gamma = 0
    assert out.phi_t == pytest.approx(phi, rel=1e-9)
    assert out.gamma_t == pytest.approx(gamma, rel=1e-9, abs=1e-15)


@pytest.fixture(scope="module")
def p62():
    return tire_properties.load(shared_path("tir", "MagicFormula62_Parameters.tir"))


@pytest.mark.parametrize("spin", [1.0, -1.0])     # spinning backwards: the same load
def test_mf62_load_from_the_penetration_is_mf61s_without_camber_and_fy(grid61, p61, p62, spin):
    rows = grid61[(grid61["in_gamma_deg"] == 0) & (grid61["in_alpha_deg"] == 0)][::3]
    t61, t62 = Tire(p61, model="steady"), Tire(p62, model="steady")
    assert p62.format == "MF6.2"
    for r in rows:
        cs = ContactState(vx=r["Vx"], vy=0.0, omega=spin * r["omega"], gamma=0.0,
                          yaw_rate=0.0, fz=None, penetration=p61.UNLOADED_RADIUS - r["Rl"])
        loads = []
        for t in (t61, t62):
            t.state.fx, t.state.fy = r["Fx"], 0.0
            loads.append(t.vertical_load(cs)[0])
        assert loads[0] > 0.0
        assert loads[1] == pytest.approx(loads[0], rel=1e-9)
