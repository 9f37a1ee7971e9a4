"""The rig helpers and the tire-rig maneuvers do what their documentation says.

Truths: report eq. 1-2 (kappa = (omega R_e - V_x) / |V_x|, tan(alpha) = V_y / |V_x|) read back
from the tyre's own output columns; the maneuver table of tire_model.maneuvers' docstring
(the report's section 4: 15 deg sine over 8 s, kappa -1 to 1 over 8 s, braking at 6 m/s^2
with kappa -0.1 to a stop, reversing +2 to -2 m/s at alpha 2 deg, step steer at 0.5 s);
report eq. 17 for the spin-slip input evaluated with numbers; a rotation of a known vector
for the rig's wheel state.
"""
import math

import numpy as np
import pytest

from tire_model import kinematics as K, maneuvers, magic_formula as mf
from tire_model.transient import Tire

DEG = math.pi / 180.0


# --- rig helpers ---------------------------------------------------------------------------

@pytest.mark.parametrize("alpha_deg,kappa", [(4.0, -0.15), (-9.0, 0.3)])
def test_contact_from_slips_default_arm_is_the_rolling_radius_straight_down(alpha_deg, kappa):
    """Without a loaded radius the centre is R_e above C (README "Frames": C below the
    centre); an upright wheel has its arm straight down, and the rig does not yaw."""
    re = 0.3021
    cs = K.contact_from_slips(20.0, kappa, alpha_deg * DEG, 0.0, 5000.0, re)
    assert cs.centre_to_contact == pytest.approx((0.0, 0.0, -re), abs=1e-15)
    assert cs.yaw_rate == 0.0 and cs.fz == 5000.0
    assert math.hypot(cs.vx, cs.vy) == pytest.approx(20.0, rel=1e-15)
    k, a = K.kinematic_slips(cs.vx, cs.vy, cs.slip_velocity_x(re))
    assert (k, a) == pytest.approx((kappa, alpha_deg * DEG), rel=1e-13)


@pytest.mark.parametrize("gamma_deg", [-5.0, 3.0])
def test_contact_from_slips_cambered_arm_has_the_loaded_radius(gamma_deg):
    g, r = gamma_deg * DEG, 0.287
    cs = K.contact_from_slips(10.0, 0.0, 0.0, g, 5000.0, 0.3, loaded_radius=r)
    # the wheel plane leans by g: the foot at +y for g > 0, the centre r cos g above C
    assert cs.centre_to_contact == pytest.approx((0.0, r * math.sin(g), -r * math.cos(g)),
                                                 abs=1e-15)
    assert cs.gamma == g and cs.yaw_rate == 0.0


@pytest.mark.parametrize("v_abs,alpha_deg,kappa", [(16.6, 6.0, 0.1), (8.0, -3.0, -0.2)])
def test_upright_wheel_state_quaternion_and_spin_by_hand(v_abs, alpha_deg, kappa):
    """The quaternion is a yaw of -alpha (its matrix turns world x to (cos a, -sin a, 0));
    the position is where it was asked; the spin gives kappa by eq. 1 with V_x = |V| cos a."""
    alpha, re = alpha_deg * DEG, 0.31
    pos, q, lin, ang = K.upright_wheel_state(v_abs, alpha, kappa, 0.3, re, x=1.5, y=-2.5)
    assert pos == (1.5, -2.5, 0.3)
    # q x q* for x = (1, 0, 0), by Hamilton products
    x, y, z, w = q
    assert math.isclose(x * x + y * y + z * z + w * w, 1.0, rel_tol=1e-15)
    heading = (w * w + x * x - y * y - z * z, 2 * (x * y + w * z), 2 * (x * z - w * y))
    assert heading == pytest.approx((math.cos(alpha), -math.sin(alpha), 0.0), abs=1e-15)
    vx = v_abs * math.cos(alpha)
    assert ang[0] == 0.0 and ang[2] == 0.0
    assert (ang[1] * re - vx) / abs(vx) == pytest.approx(kappa, rel=1e-13)
    # in the wheel frame the centre moves at V_x = |V| cos a forward and V_y = |V| sin a left
    assert lin == pytest.approx((vx, v_abs * math.sin(alpha), 0.0), rel=1e-14)


def test_spin_slip_input_is_eq17_forwards_and_backwards():
    """Report eq. 17 (Pacejka 4.76): phi = -(yaw_rate - (1 - eps_gamma) omega sin gamma) / V_x;
    the function returns |V_x| phi. Numbers: yaw 0.3 rad/s, omega 40 rad/s, gamma 3 deg,
    eps_gamma 0.25: (1 - 0.25) 40 sin 3 deg = 1.570079 rad/s."""
    camber_spin = 0.75 * 40.0 * math.sin(3 * DEG)
    assert camber_spin == pytest.approx(1.5700787, rel=1e-7)
    for vx in (12.0, -12.0):
        phi = -(0.3 - camber_spin) / vx
        got = K.spin_slip_rate_term(vx, 40.0, 3 * DEG, 0.3, 0.25)
        assert got == pytest.approx(abs(vx) * phi, rel=1e-14)
    # without eps_gamma the whole camber spin counts
    assert K.spin_slip_rate_term(5.0, 40.0, 3 * DEG, 0.0) == pytest.approx(
        40.0 * math.sin(3 * DEG), rel=1e-14)


def test_slip_velocity_is_centre_speed_minus_rolling_speed():
    """Report eq. 6-7: V_sx = V_x - omega R_e; braking (omega R_e < V_x) gives V_sx > 0."""
    cs = K.ContactState(vx=10.0, vy=0.0, omega=30.0, gamma=0.0, yaw_rate=0.0)
    assert cs.slip_velocity_x(0.3) == pytest.approx(1.0, rel=1e-14)
    assert K.kinematic_slips(10.0, 0.0, 1.0)[0] == pytest.approx(-0.1, rel=1e-14)


# --- the maneuver table --------------------------------------------------------------------

def test_report_inputs():
    """Section 4: alpha = 15 deg sin(2 pi t / 8 s); combined kappa -1 -> 1 linearly in 8 s."""
    assert maneuvers.report_alpha(2.0) == pytest.approx(15 * DEG, rel=1e-15)
    assert maneuvers.report_alpha(6.0) == pytest.approx(-15 * DEG, rel=1e-15)
    assert maneuvers.report_alpha(1.0) == pytest.approx(15 * DEG * math.sqrt(0.5), rel=1e-15)
    assert maneuvers.report_kappa(0.0) == -1.0 and maneuvers.report_kappa(8.0) == 1.0
    assert maneuvers.report_kappa(2.0) == pytest.approx(-0.5, rel=1e-15)


@pytest.fixture(scope="module")
def runs(default_params):
    return {m: maneuvers.run(m, default_params, dt=0.01, fz=6000.0)
            for m in ("lateral", "combined", "constant", "step_steer", "braking",
                      "reversing")}


def test_slip_maneuvers_have_the_documented_slips(runs):
    for m, duration in (("lateral", 8.0), ("combined", 8.0), ("constant", 4.0),
                        ("step_steer", 2.0)):
        d = runs[m]
        assert len(d["t"]) == int(round(duration / 0.01)) + 1
        assert d["t"][-1] == pytest.approx(duration, abs=1e-12)
    t = runs["lateral"]["t"]
    np.testing.assert_allclose(runs["lateral"]["alpha"], 15 * DEG * np.sin(2 * np.pi * t / 8),
                               atol=1e-12)
    np.testing.assert_allclose(runs["lateral"]["kappa"], 0.0, atol=1e-12)
    np.testing.assert_allclose(runs["combined"]["kappa"], -1.0 + 2.0 * t / 8.0, atol=1e-12)
    np.testing.assert_allclose(runs["constant"]["alpha"], 5 * DEG, rtol=1e-12)
    np.testing.assert_allclose(runs["constant"]["kappa"], 0.05, rtol=1e-10)
    d = runs["step_steer"]
    np.testing.assert_allclose(d["alpha"], np.where(d["t"] >= 0.5 - 1e-9, 5 * DEG, 0.0),
                               atol=1e-12)


def test_braking_maneuver_is_kappa_minus_tenth_to_a_stop(runs):
    d = runs["braking"]
    t_stop = 16.6 / 6.0
    assert d["t"][-1] == pytest.approx(round((t_stop + 2.0) / 0.01) * 0.01, abs=1e-12)
    rolling = d["vx"] > 0.5
    np.testing.assert_allclose(d["kappa"][rolling], -0.1, rtol=1e-10)
    np.testing.assert_allclose(d["vx"][rolling],
                               (16.6 - 6.0 * d["t"][rolling]) * math.cos(2 * DEG), rtol=1e-12)
    np.testing.assert_allclose(d["alpha"][rolling], 2 * DEG, rtol=1e-12)
    stopped = d["t"] > t_stop + 1e-9
    assert stopped.sum() > 150
    np.testing.assert_allclose(d["vx"][stopped], 0.0, atol=0.0)
    np.testing.assert_allclose(d["omega"][stopped], 0.0, atol=0.0)


def test_reversing_maneuver_keeps_alpha_positive_both_ways(runs):
    """+2 -> -2 m/s free rolling at alpha 2 deg: V_y = |V| sin 2 deg, so tan(alpha) =
    V_y / |V_x| is +2 deg forwards and backwards (README: alpha with |V_x|)."""
    d = runs["reversing"]
    np.testing.assert_allclose(d["vx"], (2.0 - d["t"]) * math.cos(2 * DEG), atol=1e-12)
    moving = np.abs(d["vx"]) > 0.05
    np.testing.assert_allclose(d["alpha"][moving], 2 * DEG, rtol=1e-12)
    np.testing.assert_allclose(d["kappa"][moving], 0.0, atol=1e-12)     # free rolling


def test_rig_rolls_at_the_effective_rolling_radius_of_its_load(default_params):
    """Free rolling (kappa = 0 in the lateral maneuver) means omega R_e = V_x with R_e of the
    prescribed load (MF effective rolling radius at that Fz)."""
    d = maneuvers.run("lateral", default_params, dt=0.01, fz=3000.0)
    tire = Tire(default_params)
    re = mf.effective_rolling_radius(tire.coeffs, 3000.0, 0.0)
    assert re != pytest.approx(default_params.UNLOADED_RADIUS, rel=1e-4)
    np.testing.assert_allclose(d["omega"] * re, d["vx"], rtol=1e-12)


def test_rig_starts_undeflected_and_relaxes_as_the_first_order_lag(runs):
    """Report eq. 14 (linear relaxation, constant V_x, alpha, Fz): a tyre undeflected at t = 0
    (the rig's first step has length zero) has tan(alpha') = tan(alpha) (1 - exp(-V_x t /
    sigma_alpha)); the same for kappa' with sigma_kappa (eq. 11)."""
    d = runs["constant"]
    assert d["alpha_t"][0] == 0.0 and d["kappa_t"][0] == 0.0
    t, vx = d["t"], d["vx"]
    sa, sk = d["sigma_alpha"], d["sigma_kappa"]
    assert np.ptp(sa) == 0.0 and np.ptp(sk) == 0.0 and np.ptp(vx) == 0.0
    np.testing.assert_allclose(np.tan(d["alpha_t"]),
                               math.tan(5 * DEG) * -np.expm1(-vx * t / sa), rtol=1e-9,
                               atol=1e-15)
    np.testing.assert_allclose(d["kappa_t"], 0.05 * -np.expm1(-vx * t / sk), rtol=1e-9,
                               atol=1e-15)


def test_rig_columns_name_their_moments(runs):
    """README "Frames and signs": My < 0 when rolling forward (rolling resistance); Mx, from
    the lateral force, takes both signs in the sine maneuver."""
    for m in ("lateral", "constant"):
        assert (runs[m]["my"] < 0.0).all(), m
    # combined: the wheel is locked (kappa = -1, no rolling) only at t = 0
    assert (runs["combined"]["my"][1:] < 0.0).all()
    assert runs["lateral"]["mx"].max() > 0.0 > runs["lateral"]["mx"].min()


def test_run_refuses_an_unknown_maneuver_and_a_bad_step(default_params):
    with pytest.raises(ValueError, match="unknown maneuver 'slalom'"):
        maneuvers.run("slalom", default_params)
    for dt in (0.0, -0.01, float("nan")):
        with pytest.raises(ValueError, match="--dt must be positive"):
            maneuvers.run("constant", default_params, dt=dt)


@pytest.mark.parametrize("vx", [2e-4, -5e-5])
def test_kinematic_slips_hold_at_a_crawl(vx):
    """Eq. 1-2 are defined for every V_x != 0: at a fraction of a millimetre per second the
    slips are still -V_sx / |V_x| and atan(V_y / |V_x|) (only V_x = 0 is undefined)."""
    k, a = K.kinematic_slips(vx, 0.3 * abs(vx), 0.1 * abs(vx))
    assert k == pytest.approx(-0.1, rel=1e-12)
    assert a == pytest.approx(math.atan(0.3), rel=1e-12)
    assert K.kinematic_slips(0.0, 0.1, 0.1) == (0.0, 0.0)


def test_frequency_columns_are_the_cornering_stiffness_and_the_relaxation_length(
        default_params):
    """`tire-rig frequency` columns: c_alpha is the cornering stiffness dFy / dtan(alpha) at
    zero slip (here by a central difference of the steady Magic Formula, which the sweep does
    not use), and sigma_alpha is the length whose lag tau = sigma / V_x the measured phase
    shows (-atan(w tau), report eq. 14)."""
    d = maneuvers.frequency_response(default_params, speeds=(20.0,), loads=(5000.0,),
                                     freqs=(4.0,))
    c = Tire(default_params).coeffs
    h = 1e-4
    fy = [mf.evaluate(c, 5000.0, 0.0, a, 0.0, 20.0).fy for a in (math.atan(h), -math.atan(h))]
    k_alpha = (fy[1] - fy[0]) / (2 * h)
    assert k_alpha > 1e4
    assert d["c_alpha"][0] == pytest.approx(k_alpha, rel=2e-3)
    wt = 2 * math.pi * 4.0 * d["sigma_alpha"][0] / 20.0
    assert d["phase_deg"][0] == pytest.approx(-math.degrees(math.atan(wt)), abs=0.1)
    assert 0.05 < d["sigma_alpha"][0] < 2.0
