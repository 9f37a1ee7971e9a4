"""MF 6.1 vertical load from the penetration, through the Tire, against MFeval's grid.

A wheel centre at height R_l above the road penetrates it by R0 - R_l (the penetration is
measured from UNLOADED_RADIUS, README "Model"). The MF 6.1 deflection is measured from the
free radius grown by the spin (MF 6.1 paper eq. 1: R_omega = R0 (Q_RE0 + Q_V1 (omega R0 /
V0)^2)), rho = R_omega - R_l, so the tyre must carry exactly MFeval's Fz at MFeval's loaded
radius R_l, spin omega and forces Fx, Fy (the Q_FCX, Q_FCY terms use the previous step's
forces). The MF 6.1 file has Q_RE0 = 0.9997 and Q_V1 = 6.2e-4, so R_omega - R0 is about
0.1 mm, some 40 N of load at the file's stiffness: a deflection measured from R0 is wrong.
"""
import numpy as np
import pytest

from tire_model.kinematics import ContactState
from tire_model.transient import Tire


def _contact(p, r):
    """The grid row as a wheel in contact, centre at MFeval's loaded radius, no load given."""
    return ContactState(vx=r["Vx"], vy=0.0, omega=r["omega"], gamma=r["gamma"], yaw_rate=0.0,
                        fz=None, penetration=p.UNLOADED_RADIUS - r["Rl"])


def test_vertical_load_from_the_loaded_radius_is_mfevals_fz(grid61, p61):
    tire = Tire(p61, model="steady")
    rows = grid61[::7]                        # 1,816 rows: every Fz, spin and force level
    rel = []
    for r in rows:
        tire.state.fx, tire.state.fy = r["Fx"], r["Fy"]
        fz, airborne = tire.vertical_load(_contact(p61, r))
        assert not airborne
        rel.append(fz / r["Fz"] - 1.0)
    worst = float(np.max(np.abs(rel)))
    print(f"MF 6.1 Fz from R0 - Rl: max relative error {worst:.2e} over {len(rows)} rows")
    assert worst <= 1e-12


def test_tire_step_carries_mfevals_fz_at_its_loaded_radius(grid61, p61):
    """The same through Tire.step (the load the forces are evaluated at), at a few spins:
    omega = 0 (kappa = -1, R_omega = Q_RE0 R0 < R0) and fast rolling (R_omega > R0)."""
    rows = grid61[(grid61["in_alpha_deg"] == 4) & np.isin(grid61["in_kappa"], (-1.0, 0.0, 0.5))]
    assert len(rows) == 30
    for r in rows:
        tire = Tire(p61, model="steady")
        tire.state.fx, tire.state.fy = r["Fx"], r["Fy"]   # the previous step's forces
        out = tire.step(0.001, _contact(p61, r))
        assert out.fz == pytest.approx(r["Fz"], rel=1e-12), (r["in_Fz_N"], r["omega"])
