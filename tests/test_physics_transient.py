"""Transient model, kinematics, frames and scheduling against independent truths (issue 11).

Each test states its truth: a physical law (energy dissipated by a damper, a time constant,
moment transfer), the report's equation evaluated by hand from the .tir coefficients, a
rotation checked against a known vector, or a rule of the README applied by hand.
"""
import math

import numpy as np
import pytest

from tire_model import frames, kinematics as K, magic_formula as mf, tire_properties
from tire_model.tire_grid import TireGrid, sample_from_wheel_state, wheel_frame_wrench
from tire_model.transient import Tire

from .conftest import shared_path

DEG = math.pi / 180.0
MS = 1_000_000
D_STANDSTILL = 770.0    # N s/m: report eq. 23 at V_x = 0, 385 (1 + cos 0)


@pytest.fixture(scope="module")
def report_params():
    return tire_properties.load(shared_path("tir", "pac2002_235_60R16.tir"))


def _damper_work(tire, make_cs, force_and_slip, freq, dt=1e-3, settle_cycles=2):
    period = 1.0 / freq
    n = int(round(period / dt))
    work, prev = 0.0, None
    for k in range((settle_cycles + 1) * n + 1):
        out = tire.step(0.0 if k == 0 else dt, make_cs(k * dt))
        fs = force_and_slip(out)
        if k > settle_cycles * n:
            work += 0.5 * (fs[0] * fs[1] + prev[0] * prev[1]) * dt
        prev = fs
    return work, n * dt


def test_lateral_low_speed_damping_dissipates_the_report_energy(default_params):
    """At standstill the contact is a spring (the deflection) in parallel with the damper of
    eq. 23-24, D = 770 N s/m. Moving the contact sideways with V_y = V0 sin(w t), the work of
    the road on the tyre over a cycle is that of the damper alone: -D V0^2 T / 2 (the spring
    returns what it stores). Sign: the damper takes energy out; size: the report's D."""
    v0, freq = 2e-4, 0.5
    tire = Tire(default_params)
    w = 2 * math.pi * freq
    work, period = _damper_work(
        tire, lambda t: K.ContactState(vx=0.0, vy=v0 * math.sin(w * t), omega=0.0, gamma=0.0,
                                       yaw_rate=0.0, fz=4000.0),
        lambda o: (o.fy, o.vy), freq)
    expected = -D_STANDSTILL * v0 * v0 * period / 2
    assert work < 0.0
    assert work == pytest.approx(expected, rel=0.01)


def test_longitudinal_low_speed_damping_dissipates_the_report_energy(default_params):
    """The same in x: a wheel at standstill rocked about its axle, slip speed V_sx =
    -omega R_e; the road force works against it with the damper's -D V_sx^2."""
    w0, freq = 5e-4, 0.5
    tire = Tire(default_params)
    w = 2 * math.pi * freq
    work, period = _damper_work(
        tire, lambda t: K.ContactState(vx=0.0, vy=0.0, omega=w0 * math.sin(w * t), gamma=0.0,
                                       yaw_rate=0.0, fz=4000.0),
        lambda o: (o.fx, o.vx - o.omega * o.re), freq)
    re = mf.effective_rolling_radius(tire.coeffs, 4000.0, 0.0)
    expected = -D_STANDSTILL * (w0 * re) ** 2 * period / 2
    assert work < 0.0
    assert work == pytest.approx(expected, rel=0.01)


def test_damping_fades_out_at_vxlow(default_params):
    """Eq. 23: D_low = 385 (1 + cos(pi |V_x| / V_low)) is zero at V_low: no damping
    contribution, so tan(alpha') is the deflection alone (= the kinematic slip in steady
    state)."""
    tire = Tire(default_params)
    c = tire.coeffs
    cs = K.ContactState(vx=c.VXLOW, vy=0.02 * c.VXLOW, omega=c.VXLOW / 0.3, gamma=0.0,
                        yaw_rate=0.0, fz=4000.0)
    for _ in range(20000):
        out = tire.step(0.005, cs)
    assert math.tan(out.alpha_t) == pytest.approx(0.02, rel=1e-6)


def _sigma_alpha_eq27(p, fz, gamma):
    """Report eq. 27 by hand from the file's coefficients."""
    v = p.values
    fz0 = v["FNOMIN"] * v["LFZO"]
    return (v["PTY1"] * math.sin(2 * math.atan(fz / (v["PTY2"] * fz0)))
            * (1 - v["PKY3"] * abs(gamma * v.get("LGAY", 1.0))) * v["UNLOADED_RADIUS"]
            * v["LSGAL"])


@pytest.mark.parametrize("gamma_deg", [0.0, 4.0, -6.0])
def test_relaxation_length_with_camber_is_the_time_constant(report_params, gamma_deg):
    """A small slip-angle step at camber gamma: the transient slip reaches 1 - 1/e of the
    step after sigma_alpha(gamma) / V_x, sigma_alpha from eq. 27 by hand (1 - PKY3 |gamma|)."""
    p = report_params
    gamma = gamma_deg * DEG
    fz, v, dt = 8000.0, 16.6, 2e-5
    tire = Tire(p)
    re = mf.effective_rolling_radius(tire.coeffs, fz, 0.0)
    base = K.contact_from_slips(v, 0.0, 0.0, gamma, fz, re)
    for _ in range(3000):                     # camber deflection settled at alpha = 0
        tire.step(1e-3, base)
    a0 = tire.step(0.0, base).alpha_t
    stepped = K.contact_from_slips(v, 0.0, 0.3 * DEG, gamma, fz, re)
    tire.step(0.0, stepped)
    t, target = 0.0, 1 - math.exp(-1)
    while True:
        out = tire.step(dt, stepped)
        t += dt
        if (math.tan(out.alpha_t) - math.tan(a0)) / (math.tan(out.alpha) - math.tan(a0)) >= target:
            break
    sigma = _sigma_alpha_eq27(p, fz, gamma)
    assert out.sigma_alpha == pytest.approx(sigma, rel=1e-12)
    assert t * abs(stepped.vx) == pytest.approx(sigma, rel=0.005)


def test_camber_relaxes_to_the_camber_angle_forwards_and_backwards(report_params):
    """Eq. 16/21: gamma' relaxes to gamma with sigma_alpha whichever way the wheel rolls
    (camber does not turn with the direction of travel)."""
    for vx in (12.0, -12.0):
        tire = Tire(report_params)
        cs = K.ContactState(vx=vx, vy=0.0, omega=vx / 0.33, gamma=3 * DEG, yaw_rate=0.0,
                            fz=6000.0)
        for _ in range(2000):
            out = tire.step(1e-3, cs)
        assert out.gamma_t == pytest.approx(3 * DEG, rel=1e-9)


def _eq25_reference(tire, fz, vx, tan_in, tan0, t_end, h=2.5e-4):
    """Eq. 25 solved independently by classical RK4: sigma(alpha') d tan(alpha')/dt +
    |V_x| tan(alpha') = |V_x| tan(alpha), with sigma(alpha') = sigma0 * |dFy/dtan(alpha')|
    / C_Fa from central differences of the steady pure-slip Magic Formula (floor 5 %)."""
    c = mf.Coefficients(tire.params, use_mode=3)
    sigma0 = tire.sigmas(fz, 0.0)[1]
    kya = abs(mf.evaluate(c, fz, 0.0, 0.0, 0.0, vx, reduce_slips=False).kya)

    def sigma(x):
        e = 1e-6
        f1 = mf.evaluate(c, fz, 0.0, math.atan(x + e), 0.0, vx, reduce_slips=False).fy
        f0 = mf.evaluate(c, fz, 0.0, math.atan(x - e), 0.0, vx, reduce_slips=False).fy
        return sigma0 * max(0.05, min(1.0, abs((f1 - f0) / (2 * e)) / kya))

    def rhs(x):
        return abs(vx) * (tan_in - x) / sigma(x)
    x, t, out = tan0, 0.0, []
    while t < t_end - 1e-12:
        k1 = rhs(x)
        k2 = rhs(x + 0.5 * h * k1)
        k3 = rhs(x + 0.5 * h * k2)
        k4 = rhs(x + h * k3)
        x += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6
        t += h
        out.append((t, x))
    return out


def test_nonlinear_relaxation_follows_eq25_in_a_large_step(report_params):
    """A slip-angle step from 2 to 12 deg with the non-linear relaxation: the transient slip
    follows an independent solution of eq. 25 (1 % of the step) at a fine step (the model
    freezes sigma over a step: first order in dt, 5 % of the step mid-transient at 0.5 ms);
    the linear model is far slower to reach the same point, so the two are told apart."""
    fz, v = 8000.0, 16.6
    tire = Tire(report_params, nonlinear=True)
    re = mf.effective_rolling_radius(tire.coeffs, fz, 0.0)
    low = K.contact_from_slips(v, 0.0, 2 * DEG, 0.0, fz, re)
    high = K.contact_from_slips(v, 0.0, 12 * DEG, 0.0, fz, re)
    for _ in range(2000):
        tire.step(1e-3, low)
    tan0 = math.tan(tire.step(0.0, low).alpha_t)
    tire.step(0.0, high)
    ref = dict((round(t, 6), x) for t, x in
               _eq25_reference(tire, fz, high.vx, high.vy / high.vx, tan0, 0.1))
    dt, worst = 2e-5, 0.0
    span = math.tan(12 * DEG) - tan0
    for k in range(1, 5001):
        out = tire.step(dt, high)
        x_ref = ref.get(round(k * dt, 6))
        if x_ref is not None:
            worst = max(worst, abs(math.tan(out.alpha_t) - x_ref) / span)
    assert worst < 0.01
    linear = Tire(report_params)
    for _ in range(2000):
        linear.step(1e-3, low)
    linear.step(0.0, high)
    for _ in range(500):
        lin_out = linear.step(dt, high)
    x_ref = ref[round(500 * dt, 6)]
    assert abs(math.tan(lin_out.alpha_t) - x_ref) / span > 0.05


# --- kinematics and frames ------------------------------------------------------------------

def _quat_axis_angle(axis, angle):
    s = math.sin(angle / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


def test_quaternion_roll_rotates_known_vectors():
    """Rotation about x by +g: y -> (0, cos g, sin g), z -> (0, -sin g, cos g); about z by
    +p: x -> (cos p, sin p, 0). Columns of the matrix are the images of the axes."""
    g, p = 0.3, 0.7
    R = frames.quat_to_matrix(*_quat_axis_angle((1, 0, 0), g))
    np.testing.assert_allclose(frames.rotate(R, (0, 1, 0)), (0, math.cos(g), math.sin(g)),
                               atol=1e-15)
    np.testing.assert_allclose(frames.rotate(R, (0, 0, 1)), (0, -math.sin(g), math.cos(g)),
                               atol=1e-15)
    Rz = frames.quat_to_matrix(*_quat_axis_angle((0, 0, 1), p))
    np.testing.assert_allclose(frames.rotate(Rz, (1, 0, 0)), (math.cos(p), math.sin(p), 0),
                               atol=1e-15)
    # yaw then roll (q = q_z q_x): R = Rz Rx, checked against the product of the two
    qz, qx = _quat_axis_angle((0, 0, 1), p), _quat_axis_angle((1, 0, 0), g)
    x1, y1, z1, w1 = qz
    x2, y2, z2, w2 = qx
    q = (w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2, w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
         w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2, w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2)
    np.testing.assert_allclose(np.array(frames.quat_to_matrix(*q)),
                               np.array(Rz) @ np.array(R), atol=1e-15)
    v = (0.2, -0.5, 0.9)
    np.testing.assert_allclose(frames.rotate_t(R, frames.rotate(R, v)), v, atol=1e-15)


def _cambered_wheel(gamma, yaw=0.0):
    """World-from-wheel rotation of a wheel yawed by ``yaw`` and leaning by ``gamma``
    (right-hand about its heading: the spin axis tilts up, z_wheel leans to -y)."""
    q_yaw, q_roll = _quat_axis_angle((0, 0, 1), yaw), _quat_axis_angle((1, 0, 0), gamma)
    Ry, Rr = (np.array(frames.quat_to_matrix(*q)) for q in (q_yaw, q_roll))
    return Ry @ Rr


def test_camber_from_a_leaning_wheel_and_its_contact_point():
    """A wheel of radius 0.3 leaning by +5 deg with its centre at height 0.3 cos(5 deg):
    gamma = +5 deg, and the contact point lies 0.3 m from the centre along -z_wheel =
    (0, sin g, -cos g) in contact axes (the wheel leans towards -y, its foot is at +y)."""
    g = 5 * DEG
    R = _cambered_wheel(g, yaw=0.4)
    h = 0.3 * math.cos(g)
    cs = K.contact_from_wheel((1.0, 2.0, h), R, (0, 0, 0), (0, 0, 0), 0.3)
    assert cs.gamma == pytest.approx(g, abs=1e-15)
    assert cs.penetration == pytest.approx(0.0, abs=1e-15)
    # centre -> contact in contact axes: along -z_wheel, which leans to -y by gamma
    np.testing.assert_allclose(cs.centre_to_contact, (0.0, 0.3 * math.sin(g), -h), atol=1e-15)
    # contact x is the heading: yaw 0.4 about z
    np.testing.assert_allclose(np.array(cs.rotation)[:, 0], (math.cos(0.4), math.sin(0.4), 0),
                               atol=1e-15)


def test_cambered_spinning_wheel_has_no_yaw_rate_and_the_books_spin():
    """A cambered wheel rolling straight spins about its tilted axis: its body angular
    velocity has a vertical component omega sin(gamma) but the carrier does not yaw.
    Its spin slip (Pacejka 4.76, eps_gamma = 0) equals that of an upright wheel turning at
    yaw rate -omega sin(gamma): phi = omega sin(gamma) / V_x."""
    g, omega, yaw_rate = 4 * DEG, 50.0, 0.2
    R = _cambered_wheel(g)
    spin_axis = R[:, 1]
    for r in (0.0, yaw_rate):
        w_world = omega * spin_axis + (0.0, 0.0, r)
        v_world = (15.0, 0.0, 0.0)
        lin, ang = R.T @ v_world, R.T @ w_world
        sample = sample_from_wheel_state(0, (0, 0, 0.3), _quat_axis_angle((1, 0, 0), g), lin,
                                         ang, 0.31)
        cs = sample.contact
        assert cs.yaw_rate == pytest.approx(r, abs=1e-12)
        assert cs.gamma == pytest.approx(g, rel=1e-12)
        # rolling: the contact material moves at v + w x r (rigid body); along x_c that is
        # V_x - omega * |r| with the spin the model uses
        Rc = np.array(cs.rotation)
        arm = Rc @ np.array(cs.centre_to_contact)
        v_material = np.array(v_world) + np.cross(w_world, arm)
        assert v_material @ Rc[:, 0] == pytest.approx(cs.vx - cs.omega * np.linalg.norm(arm),
                                                      rel=1e-12)
    vx = 15.0
    phi_camber = K.spin_slip_rate_term(vx, omega, g, 0.0) / vx
    phi_turn = K.spin_slip_rate_term(vx, omega, 0.0, -omega * math.sin(g)) / vx
    assert phi_camber == pytest.approx(omega * math.sin(g) / vx, rel=1e-12)
    assert phi_camber == pytest.approx(phi_turn, rel=1e-12)
    # turning left (positive yaw rate) at V_x > 0: phi = -yaw_rate / V_x
    assert K.spin_slip_rate_term(vx, omega, 0.0, yaw_rate) / vx == pytest.approx(-yaw_rate / vx)


def test_slip_angle_and_kappa_from_a_wheel_state():
    """Wheel heading yawed by -alpha while the centre moves along world x: V_y / V_x =
    tan(alpha) in the contact frame; spin (1 + kappa) V_x / R_e gives kappa (report eq. 1-2),
    forwards and backwards (|V_x|)."""
    for v in (10.0, -10.0):
        alpha, kappa, re = 4 * DEG, 0.05, 0.3
        yaw = -alpha
        R = _cambered_wheel(0.0, yaw)
        lin = R.T @ (v, 0.0, 0.0)
        vx = v * math.cos(alpha)
        ang = (0.0, (vx + kappa * abs(vx)) / re, 0.0)
        cs = sample_from_wheel_state(0, (0, 0, 0.3), _quat_axis_angle((0, 0, 1), yaw), lin,
                                     ang, 0.31).contact
        k, a = K.kinematic_slips(cs.vx, cs.vy, cs.slip_velocity_x(re))
        assert k == pytest.approx(kappa, rel=1e-12)
        assert a == pytest.approx(math.copysign(alpha, v), rel=1e-12)


# --- moments and output frames --------------------------------------------------------------

def test_moment_about_the_wheel_centre_is_the_transfer_of_the_contact_wrench(default_params):
    """M_centre = M_C + r x F with r the vector from the centre to C (rigid-body statics),
    for a cambered, slipping, driven wheel."""
    tire = Tire(default_params)
    re = mf.effective_rolling_radius(tire.coeffs, 5000.0, 0.0)
    cs = K.contact_from_slips(15.0, 0.08, 5 * DEG, 4 * DEG, 5000.0, re, loaded_radius=0.29)
    for _ in range(500):
        out = tire.step(0.002, cs)
    r = np.array(cs.centre_to_contact)
    expected = np.array(out.moment) + np.cross(r, np.array(out.force))
    assert all(abs(f) > 100.0 for f in out.force)
    np.testing.assert_allclose(out.moment_centre, expected, rtol=1e-12, atol=1e-9)


def test_wheel_frame_wrench_of_a_cambered_wheel_is_the_known_rotation(default_params):
    """Contact frame and wheel frame differ by the camber rotation about x: a contact force
    (Fx, Fy, Fz) is (Fx, Fy cos g + Fz sin g, -Fy sin g + Fz cos g) in the wheel frame, and
    a drive force Fx alone gives the moment -R Fx about the spin axis (the road torques back
    against the drive)."""
    g = 6 * DEG
    q = _quat_axis_angle((1, 0, 0), g)
    sample = sample_from_wheel_state(0, (0, 0, 0.29 * math.cos(g)), q, (15.0, 0, 0),
                                     (0, 50.0, 0), 0.31)
    cs = sample.contact
    tire = Tire(default_params)
    out = tire.step(0.0, cs)
    fx, fy, fz = out.force
    f_w, m_w = wheel_frame_wrench(out, sample)
    np.testing.assert_allclose(f_w, (fx, fy * math.cos(g) + fz * math.sin(g),
                                     -fy * math.sin(g) + fz * math.cos(g)), rtol=1e-12, atol=1e-9)
    Rc = np.array(out.rotation)
    Rw = np.array(frames.quat_to_matrix(*q))
    np.testing.assert_allclose(m_w, Rw.T @ Rc @ np.array(out.moment_centre), atol=1e-9)
    # upright wheel, pure drive force: moment about the axle is -R_loaded Fx (+ My)
    sample = sample_from_wheel_state(0, (0, 0, 0.29), (0, 0, 0, 1), (15.0, 0, 0),
                                     (0, 1.05 * 15.0 / 0.305, 0), 0.31)
    tire = Tire(default_params, model="steady")
    out = tire.step(0.0, sample.contact)
    f_w, m_w = wheel_frame_wrench(out, sample)
    assert out.fx > 1000.0
    assert m_w[1] == pytest.approx(out.my - 0.29 * out.fx, rel=1e-12)


def test_output_frame_ids_are_the_documented_ones(default_params):
    """README topics table: ``wrench`` in the wheel frame (``<w>.frame``), ``contact_wrench``
    in ``<w>_contact``. Offline, through the node's own message path."""
    from tire_model import node_config
    from tire_model.node_config import NodeConfig
    from tire_model.ros import cdr
    from tire_model.ros.messages import MessagePath
    cfg = NodeConfig.from_values({"wheels": ("fl", "rr"), "rate_hz": 100.0},
                                 {"fl": {"frame": "fl_hub"}})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    frame = {"fl": "fl_hub", "rr": "rr"}
    for w in ("fl", "rr"):
        raw = cdr.encode_odometry(0, "odom", frame[w], (0, 0, 0.3), (0, 0, 0, 1),
                                  (10.0, 0.3, 0), (0, 10.0 / 0.3, 0))
        assert path.on_state(w, raw, 0) is not None
    path.advance_to(0)
    path.advance_to(10 * MS)
    outs = dict(path.encoded_outputs())
    assert set(outs) == {"fl", "rr"}
    for w in ("fl", "rr"):
        assert cdr.decode_wrench_stamped(outs[w]["wrench"])[1] == frame[w]
        assert cdr.decode_wrench_stamped(outs[w]["contact_wrench"])[1] == f"{w}_contact"


# --- the substep grid ------------------------------------------------------------------------

def _vy_sample(t_ns, vy):
    return sample_from_wheel_state(t_ns, (0, 0, 0.30), (0, 0, 0, 1), (15.0, vy, 0.0),
                                   (0, 15.0 / 0.305, 0), 0.3165)


def test_substep_uses_the_newest_sample_stamped_at_or_before_its_end(default_params):
    """README "Timing": the grid is k * substep; the substep ending at t uses the newest
    wheel state stamped <= t. Samples at 0, 2.0, 2.5 and 4.0 ms (1 ms substeps): the
    substeps ending at 1..5 ms see V_y = 0, 0.1, 0.2, 0.3, 0.3 m/s (by hand)."""
    grid = TireGrid({"w": Tire(default_params)}, substep_s=0.001, max_catchup_s=1.0)
    for t_ns, vy in ((0, 0.0), (2 * MS, 0.1), (5 * MS // 2, 0.2), (4 * MS, 0.3)):
        grid.add_sample("w", _vy_sample(t_ns, vy))
    grid.advance_to(0)
    seen = []
    for k in range(1, 6):
        assert grid.advance_to(k * MS) == 1
        assert grid.model_ns == k * MS
        seen.append(round(grid.wheels["w"].output.vy, 12))
    assert seen == [0.0, 0.1, 0.2, 0.3, 0.3]


def test_grid_is_aligned_to_multiples_of_the_substep(default_params):
    """README "Timing": the grid is k * substep. A first sample stamped 11.5 ms and a tick at
    12.345 ms: the sample's own substep (ending at 12 ms) runs, never one ending at 12.345;
    a tick at 17.9 ms then runs the substeps ending at 13..17 ms: five, none into the
    future."""
    grid = TireGrid({"w": Tire(default_params)}, substep_s=0.001, max_catchup_s=1.0)
    grid.add_sample("w", _vy_sample(11_500_000, 0.1))
    grid.advance_to(12_345_000)
    assert grid.model_ns == 12 * MS
    assert grid.advance_to(17_900_000) == 5
    assert grid.model_ns == 17 * MS
    assert grid.model_ns % MS == 0


def test_vertical_damping_resists_the_compression(default_params):
    """A wheel centre moving down at 0.1 m/s compresses the tyre: its load is the spring's
    plus VERTICAL_DAMPING x 0.1 m/s, moving up at 0.1 m/s the spring's minus it (a damper
    takes energy out in both directions)."""
    tire = Tire(default_params)
    p = default_params
    R = np.eye(3)
    pen = 0.012
    loads = {}
    for vz in (-0.1, 0.1):
        cs = K.contact_from_wheel((0.0, 0.0, p.UNLOADED_RADIUS - pen), R, (10.0, 0.0, vz),
                                  (0.0, 10.0 / 0.3, 0.0), p.UNLOADED_RADIUS)
        loads[vz] = tire.vertical_load(cs)[0]
    spring = p.VERTICAL_STIFFNESS * pen
    assert loads[-0.1] == pytest.approx(spring + 0.1 * p.VERTICAL_DAMPING, rel=1e-12)
    assert loads[0.1] == pytest.approx(spring - 0.1 * p.VERTICAL_DAMPING, rel=1e-12)
