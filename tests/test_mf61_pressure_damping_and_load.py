"""An MF 6.1 tyre away from its nominal pressure and spinning either way: low-speed damping
(report eq. 23-24) and the vertical load from the penetration, against MFeval's pressure grid.

Independent truths:

- report eq. 24 at standstill, in a step of zero length (no deflection yet): the transient
  slips are the damping terms alone, kappa' = D_low (-V_sx) / K_xk and tan alpha' =
  D_low V_y / |K_ya| with D_low = 770 N s/m (eq. 23 at V_x = 0); K_xk and K_ya are the slip
  stiffnesses of the tyre as it is, i.e. at its inflation pressure and camber: MFeval's
  ``Kxk``, ``Kya`` columns of the pressure grid (P and gamma given to MFeval). The file's
  PPX1-4 and PPY1-5 move them by up to 27 % between PRESMIN and PRESMAX; PKY3 moves K_ya
  with camber;
- the MF 6.1 vertical load at MFeval's loaded radius R_l, spin and forces equals MFeval's Fz
  at every pressure of the grid (MF 6.1 paper eq. 2: the factor (1 + PFZ1 dpi));
- the vertical load does not depend on the direction of spin (mirror symmetry: a wheel
  spinning backwards at the same speed is the same deflected tyre; the MF 6.1 paper's speed
  terms are Q_V1 omega^2 and Q_V2 |omega|).
"""
import math

import numpy as np
import pytest

from tire_model.kinematics import ContactState
from tire_model.transient import LOW_SPEED_DAMPING, Tire

D_LOW = 770.0     # N s/m at standstill: report eq. 23, 2 x 385
PRESSURES = (200000.0, 400000.0)     # PRESMIN and PRESMAX of the file, NOMPRES 260 kPa


def _row(grid, pressure, fz, gamma_deg):
    at = grid[(grid["in_P_Pa"] == pressure) & (grid["in_Fz_N"] == fz)
              & (grid["in_gamma_deg"] == gamma_deg) & (grid["in_kappa"] == 0.0)
              & (grid["in_alpha_deg"] == 0.0)]
    assert len(at) == 1
    return at[0]


def test_the_slip_stiffnesses_move_with_pressure_and_camber(grid61_pressure):
    """The premise: the grid's K_xk, K_ya differ between the pressures and cambers used."""
    lo, hi = _row(grid61_pressure, 200000.0, 6000.0, 0.0), _row(grid61_pressure, 400000.0,
                                                               6000.0, 0.0)
    cam = _row(grid61_pressure, 200000.0, 6000.0, 3.0)
    assert abs(lo["Kxk"] / hi["Kxk"] - 1.0) > 0.05
    assert abs(lo["Kya"] / hi["Kya"] - 1.0) > 0.05
    assert abs(cam["Kya"] / lo["Kya"] - 1.0) > 0.01


@pytest.mark.parametrize("pressure", PRESSURES)
@pytest.mark.parametrize("fz", [2000.0, 6000.0, 10000.0])
@pytest.mark.parametrize("gamma_deg", [0.0, 3.0])
def test_standstill_damping_uses_the_stiffnesses_at_pressure_and_camber(
        grid61_pressure, p61, pressure, fz, gamma_deg):
    row = _row(grid61_pressure, pressure, fz, gamma_deg)
    omega, vy = 2.0, 0.05
    tire = Tire(p61, pressure=pressure)
    out = tire.step(0.0, ContactState(vx=0.0, vy=vy, omega=omega, gamma=gamma_deg * math.pi
                                      / 180.0, yaw_rate=0.0, fz=fz))
    assert out.flags & LOW_SPEED_DAMPING
    assert tire.state.u == 0.0 and tire.state.v_alpha == 0.0     # no time: no deflection
    vsx = 0.0 - omega * out.re                                    # eq. 6-7 at V_x = 0
    assert out.kappa_t == pytest.approx(-D_LOW * vsx / row["Kxk"], rel=1e-9)
    assert math.tan(out.alpha_t) == pytest.approx(D_LOW * vy / abs(row["Kya"]), rel=1e-9)


def _contact(p, r, omega):
    return ContactState(vx=r["Vx"], vy=0.0, omega=omega, gamma=r["gamma"], yaw_rate=0.0,
                        fz=None, penetration=p.UNLOADED_RADIUS - r["Rl"])


@pytest.mark.parametrize("pressure", [200000.0, 230000.0, 330000.0, 400000.0])
def test_vertical_load_from_the_loaded_radius_at_pressure_is_mfevals(grid61_pressure, p61,
                                                                     pressure):
    rows = grid61_pressure[grid61_pressure["in_P_Pa"] == pressure][::3]
    assert len(rows) > 100
    tire = Tire(p61, model="steady", pressure=pressure)
    worst = 0.0
    for r in rows:
        tire.state.fx, tire.state.fy = r["Fx"], r["Fy"]
        fz, airborne = tire.vertical_load(_contact(p61, r, r["omega"]))
        assert not airborne
        worst = max(worst, abs(fz / r["Fz"] - 1.0))
    print(f"MF 6.1 Fz from R0 - Rl at {pressure:.0f} Pa: max relative error {worst:.2e}")
    assert worst <= 1e-12


def test_vertical_load_does_not_depend_on_the_direction_of_spin(grid61, p61):
    rows = grid61[(grid61["in_alpha_deg"] == 0) & (grid61["in_kappa"] == 0.0)]
    tire = Tire(p61, model="steady")
    assert p61.values["Q_V2"] != 0.0        # the speed term of the stiffness is there
    for r in rows:
        loads = []
        for omega in (r["omega"], -r["omega"]):
            tire.state.fx, tire.state.fy = r["Fx"], r["Fy"]
            loads.append(tire.vertical_load(_contact(p61, r, omega))[0])
        assert loads[0] == pytest.approx(r["Fz"], rel=1e-12)
        assert loads[1] == pytest.approx(r["Fz"], rel=1e-12)
    assert np.all(rows["omega"] > 30.0)


def test_stepping_settles_at_mfevals_load_and_forces_together(grid61, p61):
    """The MF 6.1 load takes the forces of the step before (Q_FCX Fx, Q_FCY Fy; README
    "Model"), the forces take the load: stepped at MFeval's loaded radius, spin and slip from
    no force, the steady tyre settles at the fixed point MFeval solved, its Fz, Fx and Fy
    together (the Fx and Fy terms differ: Q_FCX -0.02, Q_FCY 0.26)."""
    rows = grid61[(grid61["in_alpha_deg"] == 6) & (grid61["in_gamma_deg"] == 0)
                  & (np.isclose(grid61["in_kappa"], -0.3) | np.isclose(grid61["in_kappa"], 0.2))]
    assert len(rows) == 10
    for r in rows:
        tire = Tire(p61, model="steady")
        re = r["Re"]
        for _ in range(40):
            # the spin that gives the row's kappa with our own rolling radius (MFeval's omega
            # is its estimate from its Re, ~1e-5 off ours, which would move kappa by as much)
            cs = ContactState(vx=r["Vx"], vy=r["Vx"] * math.tan(r["alpha"]),
                              omega=r["Vx"] * (1.0 + r["kappa"]) / re, gamma=0.0, yaw_rate=0.0,
                              fz=None, penetration=p61.UNLOADED_RADIUS - r["Rl"])
            out = tire.step(0.001, cs)
            re = out.re
        assert out.kappa == pytest.approx(r["kappa"], rel=1e-9)
        # the spin then differs from MFeval's by ~1e-5 (Q_V2 |omega|, Q_V1 omega^2, R_e):
        # measured 6e-6 at most in Fz, Fx, Fy; a force in the other's place moves Fz by
        # several per cent
        assert out.fz == pytest.approx(r["Fz"], rel=1e-5)
        assert out.fx == pytest.approx(r["Fx"], rel=1e-5)
        assert out.fy == pytest.approx(r["Fy"], rel=1e-5)


@pytest.mark.parametrize("pressure", [200000.0, 330000.0, 400000.0])
def test_rolling_radius_at_pressure_is_mfevals(grid61_pressure, p61, pressure):
    """The effective rolling radius R_e (the slip velocity V_sx = V_x - omega R_e, report
    eq. 6-7) at the tyre's pressure: the vertical stiffness grows with PFZ1 dpi, so R_e does;
    MFeval's Re column at the given P, Fz and omega."""
    rows = grid61_pressure[(grid61_pressure["in_P_Pa"] == pressure)
                           & (grid61_pressure["in_alpha_deg"] == 0)][::5]
    tire = Tire(p61, model="steady", pressure=pressure)
    for r in rows:
        out = tire.step(0.001, ContactState(vx=r["Vx"], vy=0.0, omega=r["omega"],
                                            gamma=r["gamma"], yaw_rate=0.0, fz=r["Fz"]))
        assert out.re == pytest.approx(r["Re"], rel=1e-12)
        assert out.kappa == pytest.approx(-(r["Vx"] - r["omega"] * r["Re"]) / r["Vx"],
                                          rel=1e-9, abs=1e-12)
