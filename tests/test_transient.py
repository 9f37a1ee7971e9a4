"""Transient single-contact-point model against the report and physical invariants."""
import math

import numpy as np
import pytest

from tire_model import kinematics as K, magic_formula as mf, tire_properties, maneuvers
from tire_model.transient import AIRBORNE, Tire, exact_step

from .conftest import shared_path

DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def report_params():
    return tire_properties.load(shared_path("tir", "pac2002_235_60R16.tir"))


def _settle(tire, cs, dt=0.01, steps=3000):
    for _ in range(steps):
        out = tire.step(dt, cs)
    return out


@pytest.mark.parametrize("fz", [2000.0, 4000.0, 8000.0])
@pytest.mark.parametrize("kappa,alpha", [(0.05, 2 * DEG), (-0.3, -8 * DEG), (0.8, 12 * DEG)])
def test_constant_slip_converges_to_steady_state(default_params, fz, kappa, alpha):
    tire = Tire(default_params)
    re = mf.effective_rolling_radius(tire.coeffs, fz, 0.0)
    cs = K.contact_from_slips(16.6, kappa, alpha, 0.0, fz, re)
    out = _settle(tire, cs)
    ss = mf.evaluate(tire.coeffs, fz, out.kappa, out.alpha, 0.0, cs.vx, cs.omega,
                     reduce_slips=False)
    assert out.kappa == pytest.approx(kappa, rel=1e-12)
    for ch in ("fx", "fy", "mz", "mx", "my"):
        assert getattr(out, ch) == pytest.approx(getattr(ss, ch), rel=1e-9, abs=1e-9), ch


@pytest.mark.parametrize("which", ["kappa", "alpha"])
def test_slip_step_time_constant(report_params, which):
    tire = Tire(report_params)
    fz, dt = 8000.0, 1e-5
    re = mf.effective_rolling_radius(tire.coeffs, fz, 0.0)
    kappa, alpha = (0.01, 0.0) if which == "kappa" else (0.0, 0.5 * DEG)
    cs = K.contact_from_slips(16.6, kappa, alpha, 0.0, fz, re)
    sk, sa = tire.sigmas(fz, 0.0)
    tau = (sk if which == "kappa" else sa) / abs(cs.vx)
    tire.step(0.0, cs)      # inputs jump at t = 0: no ramp from a previous sample
    t, frac = 0.0, 0.0
    target = 1.0 - math.exp(-1.0)
    while frac < target:
        out = tire.step(dt, cs)
        t += dt
        frac = (out.kappa_t / out.kappa if which == "kappa"
                else math.tan(out.alpha_t) / math.tan(out.alpha))
    assert t == pytest.approx(tau, rel=0.01)


def test_exact_step_matches_closed_form():
    # dx/dt = a - b x with a linear from a0 to a1: compare with a fine reference
    x0, a0, a1, b, h = 0.3, -1.0, 2.0, 5.0, 0.4
    n = 200000
    x = x0
    for i in range(n):   # RK4 reference
        t = i * h / n
        f = lambda tt, xx: a0 + (a1 - a0) * tt / h - b * xx  # noqa: E731
        k1 = f(t, x); k2 = f(t + h / n / 2, x + h / n / 2 * k1)
        k3 = f(t + h / n / 2, x + h / n / 2 * k2); k4 = f(t + h / n, x + h / n * k3)
        x += h / n / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert exact_step(x0, a0, a1, b, h) == pytest.approx(x, rel=1e-12)
    assert exact_step(x0, a0, a1, 0.0, h) == pytest.approx(x0 + h * (a0 + a1) / 2, rel=1e-15)
    assert exact_step(x0, a0, a1, 1e12, h) == pytest.approx(a1 / 1e12, abs=1e-12)  # stiff


def test_standstill_with_noise_stays_bounded(report_params):
    d = maneuvers.run("standstill", report_params, dt=0.001, fz=8000.0)
    f = np.hypot(d["fx"], d["fy"])
    mu_fz = 1.2 * 8000.0
    assert np.all(np.isfinite(f)) and np.all(np.isfinite(d["mz"]))
    assert f.max() < 0.05 * mu_fz            # noise of 1 mm/s gives tens of N, not kN
    n = len(f) // 6
    rms = [np.sqrt(np.mean(f[i * n:(i + 1) * n] ** 2)) for i in range(6)]
    # no instability: the last 10 s are no worse than a random walk of the input noise
    assert rms[-1] <= 3.0 * rms[1], rms


@pytest.mark.parametrize("maneuver", ["braking", "reversing"])
def test_no_force_jumps_through_standstill(report_params, maneuver):
    d = maneuvers.run(maneuver, report_params, dt=0.001, fz=8000.0)
    mu_fz = 1.2 * 8000.0
    for ch in ("fx", "fy"):
        jumps = np.abs(np.diff(d[ch]))
        assert jumps.max() <= 0.05 * mu_fz, (ch, jumps.max(), d["t"][jumps.argmax()])
    assert np.all(np.isfinite(d["mz"]))
    assert np.abs(np.diff(d["mz"])).max() <= 0.05 * mu_fz * 0.05   # 5 cm lever


@pytest.mark.parametrize("maneuver", ["lateral", "combined"])
def test_report_maneuvers_converge_in_dt(report_params, maneuver):
    ref = maneuvers.run(maneuver, report_params, dt=1e-4)
    for dt in (0.01, 0.001):
        d = maneuvers.run(maneuver, report_params, dt=dt)
        k = int(round(dt / 1e-4))
        for ch in ("fx", "fy", "mz"):
            r = ref[ch][::k]
            rel = np.sqrt(np.mean((d[ch] - r) ** 2)) / np.sqrt(np.mean(r ** 2))
            assert rel <= 0.005, (dt, ch, rel)


def test_pure_lateral_shows_lag_loop(report_params):
    """Report figure 3: with transient slips Fy(alpha) is a loop, with kinematic slips not."""
    tr = maneuvers.run("lateral", report_params, dt=0.01, model="transient")
    ss = maneuvers.run("lateral", report_params, dt=0.01, model="steady")
    def loop_area(d):   # over the whole period: alpha goes 0 -> 15 -> -15 -> 0 deg
        a, f = d["alpha"], d["fy"]
        return abs(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(a)))
    scale = np.ptp(tr["fy"]) * np.ptp(tr["alpha"])
    assert loop_area(tr) > 0.02 * scale
    assert loop_area(ss) < 1e-3 * scale
    i = int(round(4.0 / 0.01))         # alpha crosses zero going negative at t = 4 s
    assert tr["alpha_t"][i] > 0.0       # the transient slip still lags behind
    assert tr["fy"][i] < ss["fy"][i]    # so Fy has not yet come back (ISO: Fy < 0 for a > 0)


def test_airborne_gives_zero_forces(default_params):
    tire = Tire(default_params)
    cs = K.ContactState(vx=10.0, vy=0.5, omega=30.0, gamma=0.0, yaw_rate=0.0,
                        penetration=-0.01)
    out = tire.step(0.01, cs)
    assert out.flags & AIRBORNE and (out.fx, out.fy, out.fz, out.mz) == (0.0, 0.0, 0.0, 0.0)


def test_state_save_restore_replays_identically(default_params):
    tire = Tire(default_params)
    re = mf.effective_rolling_radius(tire.coeffs, 4000.0, 0.0)
    seq = [K.contact_from_slips(15.0, 0.1 * math.sin(i / 7), 0.1 * math.cos(i / 5), 0.0,
                                4000.0, re) for i in range(50)]
    for cs in seq[:20]:
        tire.step(0.005, cs)
    saved = tire.get_state()
    first = [tire.step(0.005, cs) for cs in seq[20:]]
    tire.set_state(saved)
    again = [tire.step(0.005, cs) for cs in seq[20:]]
    assert [o.as_dict() for o in first] == [o.as_dict() for o in again]


def test_mirrored_tyre_on_the_other_side(default_params):
    p = default_params.with_values(PHY1=0.003, PVY1=0.02)        # make it asymmetric
    left, right = Tire(p, side="left"), Tire(p, side="right")   # file says LEFT
    re = mf.effective_rolling_radius(left.coeffs, 4000.0, 0.0)
    a = K.contact_from_slips(16.0, 0.05, 3 * DEG, 0.02, 4000.0, re)
    b = K.contact_from_slips(16.0, 0.05, -3 * DEG, -0.02, 4000.0, re)
    la, rb = _settle(left, a, steps=500), _settle(right, b, steps=500)
    assert rb.fx == pytest.approx(la.fx, rel=1e-12)
    assert rb.fy == pytest.approx(-la.fy, rel=1e-12)
    assert rb.mz == pytest.approx(-la.mz, rel=1e-12)


def test_nonlinear_relaxation_is_shorter_at_large_slip(report_params):
    lin, nl = Tire(report_params), Tire(report_params, nonlinear=True)
    re = mf.effective_rolling_radius(lin.coeffs, 8000.0, 0.0)
    cs = K.contact_from_slips(16.6, 0.0, 12 * DEG, 0.0, 8000.0, re)
    o_lin, o_nl = _settle(lin, cs, steps=400), _settle(nl, cs, steps=400)
    assert o_nl.sigma_alpha < 0.5 * o_lin.sigma_alpha
    assert o_nl.fy == pytest.approx(o_lin.fy, rel=1e-9)          # same steady state


def test_pacejka_relaxation_form(report_params):
    t = Tire(report_params, relaxation_form="pacejka", c_fx=161000.0, c_fy=144000.0)
    out = t.step(0.01, K.contact_from_slips(16.6, 0.0, 0.0, 0.0, 8000.0, 0.33))
    assert round(out.sigma_kappa, 2) == 1.29 and round(out.sigma_alpha, 3) == 0.725
