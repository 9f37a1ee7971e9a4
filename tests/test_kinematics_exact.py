"""Wheel-state kinematics and output frames of a general pose, against hand geometry.

Every truth here is built by hand in the test, independently of tire_model.frames:

- rotations are quaternions composed by Hamilton products and applied to vectors as
  q v q* (never the library's matrix): a wheel heading ``yaw`` about world z, leaning by
  camber ``g`` about its heading, turned by ``spin`` about its own axis. A pure yaw hides a
  transposed matrix; this pose has all three angles, so every entry of the matrix counts;
- the geometry of a leaning wheel (README "Frames and signs"): spin axis
  e_y = (-sin yaw cos g, cos yaw cos g, sin g) in the world, contact heading
  x_c = (cos yaw, sin yaw, 0), y_c = (-sin yaw, cos yaw, 0), sin(gamma) = e_y . up; the
  centre lies (h - road) / cos g from the road along the wheel plane, its contact point at
  (0, L sin g, -L cos g) in contact axes, on the road;
- the body angular velocity w = a e_y + b z + c x_c (spin a, carrier yaw rate b, carrier roll
  rate c): the yaw rate is b, the spin about the axis w . e_y;
- the wrench about the wheel centre is the contact wrench moved by rigid-body statics,
  M_centre = M_C + r x F (r: centre to contact point), expressed in the wheel frame by
  projecting onto the wheel's axes (README topics table: ``wrench`` in the wheel frame,
  ``contact_wrench`` in ``<w>_contact`` about C).
"""
import math

import numpy as np
import pytest

from tire_model import kinematics as K, node_config
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath
from tire_model.tire_grid import TireGrid, sample_from_wheel_state, wheel_frame_wrench
from tire_model.transient import (I_GAMMA, I_OMEGA, I_PENETRATION, I_PENETRATION_RATE,
                                  I_RPC_X, I_RPC_Y, I_RPC_Z, I_VX, I_VY, I_YAW_RATE, Tire)

from .hand_rotations import axis_angle, qmul, qrot, qrot_inv

DEG = math.pi / 180.0
MS = 1_000_000


def pose(yaw, g, spin):
    """Heading yaw about world z, camber g about the heading, spin about the wheel axis."""
    return qmul(axis_angle((0, 0, 1), yaw),
                qmul(axis_angle((1, 0, 0), g), axis_angle((0, 1, 0), spin)))


def matrix(q):
    """World-from-wheel rotation: its columns are the wheel axes rotated into the world."""
    return np.column_stack([qrot(q, e) for e in np.eye(3)])


POSES = [  # yaw, camber, spin angle [deg], road height [m]
    (35.0, 4.0, 120.0, 0.0),
    (-120.0, -6.0, -50.0, 0.7),
    (160.0, 2.5, 10.0, -1.3),
]
R0 = 0.31


class Case:
    """A wheel in a general pose moving and turning, with its hand-derived contact numbers."""

    def __init__(self, yaw_deg, g_deg, spin_deg, road):
        yaw, g = yaw_deg * DEG, g_deg * DEG
        self.q = pose(yaw, g, spin_deg * DEG)
        self.road, self.g = road, g
        self.length = 0.295                               # centre to road in the wheel plane
        self.h = road + self.length * math.cos(g)
        self.pos = np.array([3.0, -2.0, self.h])
        self.ey = np.array([-math.sin(yaw) * math.cos(g), math.cos(yaw) * math.cos(g),
                            math.sin(g)])
        self.xc = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        self.yc = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
        self.v = self.xc * 14.0 + self.yc * 0.9 + np.array([0.0, 0.0, -0.25])
        self.spin, self.yaw_rate, self.roll_rate = 45.0, 0.35, -0.2
        self.w = self.spin * self.ey + self.yaw_rate * np.array([0, 0, 1.0]) \
            + self.roll_rate * self.xc
        self.lin, self.ang = qrot_inv(self.q, self.v), qrot_inv(self.q, self.w)
        # centre -> contact point: down the wheel plane, L long
        self.arm_c = np.array([0.0, self.length * math.sin(g), -self.length * math.cos(g)])
        self.rc = np.column_stack((self.xc, self.yc, (0.0, 0.0, 1.0)))   # world <- contact

    def check(self, cs_vx, cs_vy, omega, gamma, yaw_rate, pen, pen_rate, arm, rotation):
        assert cs_vx == pytest.approx(14.0, rel=1e-12)
        assert cs_vy == pytest.approx(0.9, rel=1e-12)
        assert omega == pytest.approx(float(self.w @ self.ey), rel=1e-12)
        assert gamma == pytest.approx(self.g, rel=1e-12)
        assert yaw_rate == pytest.approx(self.yaw_rate, rel=1e-12)
        assert pen == pytest.approx(R0 - self.length, rel=1e-12)
        assert pen_rate == pytest.approx(0.25 / math.cos(self.g), rel=1e-12)
        np.testing.assert_allclose(arm, self.arm_c, rtol=0, atol=1e-14)
        np.testing.assert_allclose(np.array(rotation), self.rc, rtol=0, atol=1e-15)
        # the contact point is on the road, in the wheel plane
        c = self.pos + self.rc @ np.asarray(arm)
        assert c[2] == pytest.approx(self.road, abs=1e-14)
        assert float((c - self.pos) @ self.ey) == pytest.approx(0.0, abs=1e-14)


@pytest.mark.parametrize("yaw_deg,g_deg,spin_deg,road", POSES)
def test_hand_pose_helper_is_the_leaning_wheel(yaw_deg, g_deg, spin_deg, road):
    """The test's own rotation: the spin axis of the composed quaternion is the leaning
    wheel's (0, cos g, sin g) turned by the heading, whatever the spin angle."""
    case = Case(yaw_deg, g_deg, spin_deg, road)
    np.testing.assert_allclose(qrot(case.q, (0, 1, 0)), case.ey, atol=1e-15)


@pytest.mark.parametrize("yaw_deg,g_deg,spin_deg,road", POSES)
def test_contact_from_wheel_of_a_general_pose(yaw_deg, g_deg, spin_deg, road):
    case = Case(yaw_deg, g_deg, spin_deg, road)
    cs = K.contact_from_wheel(case.pos, matrix(case.q), case.v, case.w, R0, road_height=road)
    case.check(cs.vx, cs.vy, cs.omega, cs.gamma, cs.yaw_rate, cs.penetration,
               cs.penetration_rate, cs.centre_to_contact, cs.rotation)


@pytest.mark.parametrize("yaw_deg,g_deg,spin_deg,road", POSES)
def test_wheel_state_message_of_a_general_pose(yaw_deg, g_deg, spin_deg, road):
    """The node's path: quaternion and wheel-frame twist as nav_msgs/Odometry carries them."""
    case = Case(yaw_deg, g_deg, spin_deg, road)
    s = sample_from_wheel_state(0, case.pos, case.q, case.lin, case.ang, R0, road_height=road)
    r = s.row
    case.check(r[I_VX], r[I_VY], r[I_OMEGA], r[I_GAMMA], r[I_YAW_RATE], r[I_PENETRATION],
               r[I_PENETRATION_RATE], (r[I_RPC_X], r[I_RPC_Y], r[I_RPC_Z]),
               s.contact.rotation)
    np.testing.assert_allclose(np.array(s.wheel_rotation), matrix(case.q), atol=1e-15)
    cs = s.contact
    case.check(cs.vx, cs.vy, cs.omega, cs.gamma, cs.yaw_rate, cs.penetration,
               cs.penetration_rate, cs.centre_to_contact, cs.rotation)


def test_wheel_below_a_raised_road_is_refused_and_above_it_accepted():
    """README "Input limits": a centre below the road surface (z = road_height) is refused."""
    from tire_model.tire_grid import InputRejected
    q = (0.0, 0.0, 0.0, 1.0)
    with pytest.raises(InputRejected) as e:
        sample_from_wheel_state(0, (0, 0, 0.5), q, (10, 0, 0), (0, 30, 0), R0, road_height=0.6)
    assert e.value.kind == "position"
    s = sample_from_wheel_state(0, (0, 0, 0.5), q, (10, 0, 0), (0, 30, 0), R0,
                                road_height=0.2)
    assert s.row[I_PENETRATION] == pytest.approx(R0 - 0.3, rel=1e-12)
    s = sample_from_wheel_state(0, (0, 0, -0.5), q, (10, 0, 0), (0, 30, 0), R0,
                                road_height=-0.75)
    assert s.row[I_PENETRATION] == pytest.approx(R0 - 0.25, rel=1e-12)


def _hand_wheel_wrench(case, force_c, moment_c):
    """(force, moment about the centre) in the wheel frame from the ISO-W contact wrench."""
    f_world = case.rc @ np.asarray(force_c)
    m_world = case.rc @ np.asarray(moment_c) + np.cross(case.rc @ case.arm_c, f_world)
    return qrot_inv(case.q, f_world), qrot_inv(case.q, m_world)


@pytest.mark.parametrize("model", ["steady", "transient"])
@pytest.mark.parametrize("yaw_deg,g_deg,spin_deg,road", POSES)
def test_published_wrench_is_the_contact_wrench_moved_to_the_centre(model, yaw_deg, g_deg,
                                                                    spin_deg, road):
    """Through the node's message path (offline): ``wrench`` (frame = the wheel's frame) is
    ``contact_wrench`` (frame ``<w>_contact``, about C) moved to the wheel centre and turned
    into the wheel frame; the slip array carries the contact-frame velocities."""
    case = Case(yaw_deg, g_deg, spin_deg, road)
    cfg = NodeConfig.from_values({"wheels": ("fl",), "rate_hz": 100.0, "model": model,
                                  "road_height": road}, {"fl": {"frame": "fl_hub"}})
    tires = node_config.load_tires(cfg)
    path = MessagePath(cfg, tires)
    r0 = float(tires["fl"].UNLOADED_RADIUS)
    # the centre placed 2 cm into the road: a load from the deflection
    case.length = r0 - 0.02
    h = road + case.length * math.cos(case.g)
    case.pos = np.array([3.0, -2.0, h])
    case.arm_c = np.array([0.0, case.length * math.sin(case.g),
                           -case.length * math.cos(case.g)])
    stamps = (0, 10 * MS)
    for t in stamps:
        raw = cdr.encode_odometry(t, "odom", "fl_hub", case.pos, case.q, case.lin, case.ang)
        assert path.on_state("fl", raw, t) is not None
        path.advance_to(t)
    outs = dict(path.encoded_outputs())["fl"]
    _, frame_w, f_w, m_w = cdr.decode_wrench_stamped(outs["wrench"])
    _, frame_c, f_c, m_c = cdr.decode_wrench_stamped(outs["contact_wrench"])
    assert (frame_w, frame_c) == ("fl_hub", "fl_contact")
    assert f_c[2] > 100.0 and abs(f_c[1]) > 10.0 and abs(m_c[0]) > 0.1
    f_hand, m_hand = _hand_wheel_wrench(case, f_c, m_c)
    np.testing.assert_allclose(f_w, f_hand, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(m_w, m_hand, rtol=1e-12, atol=1e-9)
    # the slip array (README topics table): model time [s], kinematic slips, contact-frame
    # velocities, the load of the contact wrench
    pytest.importorskip("rclpy", reason="rclpy not installed: run scripts/test.sh")
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Float64MultiArray
    m = deserialize_message(outs["slip"], Float64MultiArray)
    s = dict(zip(m.layout.dim[0].label.split(","), m.data))
    assert s["t"] == pytest.approx(0.010, abs=1e-15)
    assert (s["vx"], s["vy"]) == pytest.approx((14.0, 0.9), rel=1e-12)
    assert s["omega"] == pytest.approx(float(case.w @ case.ey), rel=1e-12)
    assert s["fz"] == f_c[2]
    assert s["alpha"] == pytest.approx(math.atan(0.9 / 14.0), rel=1e-12)
    assert s["kappa"] == pytest.approx((s["omega"] * s["re"] - 14.0) / 14.0, rel=1e-9)


@pytest.mark.parametrize("yaw_deg,g_deg,spin_deg,road", POSES)
def test_wheel_frame_wrench_of_a_general_pose(default_params, yaw_deg, g_deg, spin_deg, road):
    """The Python path (TireGrid output, wheel_frame_wrench) with a prescribed load: the same
    statics, the contact wrench taken from the output itself."""
    case = Case(yaw_deg, g_deg, spin_deg, road)
    grid = TireGrid({"w": Tire(default_params, model="steady")}, 0.001)
    s = sample_from_wheel_state(0, case.pos, case.q, case.lin, case.ang, R0, road_height=road,
                                fz=4000.0)
    grid.add_sample("w", s)
    grid.advance_to(0)
    out = grid.wheels["w"].output
    assert out.fz == 4000.0            # the prescribed load, not the one from the deflection
    np.testing.assert_allclose(np.array(out.rotation), case.rc, atol=1e-15)
    assert abs(out.fy) > 10.0 and abs(out.fx) > 10.0
    f_w, m_w = wheel_frame_wrench(out, grid.wheels["w"].sample)
    f_hand, m_hand = _hand_wheel_wrench(case, out.force, out.moment)
    np.testing.assert_allclose(f_w, f_hand, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(m_w, m_hand, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("yaw_deg,g_deg,spin_deg,road", POSES)
def test_sample_built_from_a_contact_state_keeps_both_frames(default_params, yaw_deg, g_deg,
                                                             spin_deg, road):
    """WheelSample(stamp, contact, wheel_rotation) (the offline way in): the contact heading
    and the wheel's rotation come back as given, and the wrench it yields in the wheel frame
    is the hand-moved contact wrench."""
    from tire_model.tire_grid import WheelSample
    case = Case(yaw_deg, g_deg, spin_deg, road)
    cs = K.contact_from_wheel(case.pos, matrix(case.q), case.v, case.w, R0, road_height=road)
    cs.fz = 4500.0
    s = WheelSample(0, cs, matrix(case.q))
    np.testing.assert_allclose(np.array(s.contact.rotation), case.rc, atol=1e-15)
    np.testing.assert_allclose(np.array(s.wheel_rotation), matrix(case.q), atol=1e-15)
    grid = TireGrid({"w": Tire(default_params, model="steady")}, 0.001)
    grid.add_sample("w", s)
    grid.advance_to(0)
    out = grid.wheels["w"].output
    f_w, m_w = wheel_frame_wrench(out, grid.wheels["w"].sample)
    f_hand, m_hand = _hand_wheel_wrench(case, out.force, out.moment)
    np.testing.assert_allclose(f_w, f_hand, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(m_w, m_hand, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("arm", [(0.04, 0.012, -0.29), (-0.03, -0.02, -0.30)])
def test_moment_transfer_with_a_contact_point_off_the_wheel_plane(default_params, arm):
    """ContactState.centre_to_contact given by the user (a co-simulation's own contact point,
    ahead of or behind the centre): every component of r counts in M_C + r x F."""
    cs = K.ContactState(vx=15.0, vy=1.0, omega=1.06 * 15.0 / 0.305, gamma=3 * DEG,
                        yaw_rate=0.0, fz=5000.0, centre_to_contact=arm)
    tire = Tire(default_params)
    for _ in range(300):
        out = tire.step(0.002, cs)
    assert min(abs(f) for f in out.force) > 300.0
    expected = np.array(out.moment) + np.cross(np.array(arm), np.array(out.force))
    np.testing.assert_allclose(out.moment_centre, expected, rtol=1e-12, atol=1e-9)


def test_slip_values_are_the_named_fields(default_params):
    """tire_grid.slip_values: the SLIP_FIELDS of an output, each the output's value of that
    name, t the model time in seconds (README topics table, ``slip``)."""
    from tire_model.tire_grid import SLIP_FIELDS, slip_values
    cs = K.contact_from_slips(12.0, 0.07, 4 * DEG, 2 * DEG, 4200.0, 0.3)
    tire = Tire(default_params)
    for _ in range(20):
        out = tire.step(0.001, cs)
    got = dict(zip(SLIP_FIELDS, slip_values(out, 1_500_000_000), strict=True))
    assert got.pop("t") == 1.5
    assert got.pop("flags") == float(out.flags)
    assert len(set(got.values())) == len(got)       # all distinct: a swap would show
    for name, value in got.items():
        assert value == getattr(out, name), name
