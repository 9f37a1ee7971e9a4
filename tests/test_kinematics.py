"""Wheel state to contact kinematics (REP 103 world, ISO-W contact frame)."""
import math

import numpy as np
import pytest

from tire_model import kinematics as K


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def test_upright_wheel_rolling_forward():
    r0, h = 0.3, 0.29
    cs = K.contact_from_wheel([5.0, 2.0, h], np.eye(3), [10.0, 0.5, 0.0], [0.0, 10.0 / 0.29, 0],
                              r0)
    assert cs.vx == 10.0 and cs.vy == 0.5 and cs.gamma == 0.0
    assert cs.omega == pytest.approx(10.0 / 0.29)
    assert cs.penetration == pytest.approx(0.01)
    np.testing.assert_allclose(cs.centre_to_contact, [0, 0, -h], atol=1e-15)
    kappa, alpha = K.kinematic_slips(cs.vx, cs.vy, cs.slip_velocity_x(0.29))
    assert kappa == pytest.approx(0.0, abs=1e-15)
    assert alpha == pytest.approx(math.atan(0.05))   # positive alpha: moving to the left


def test_heading_and_yaw():
    yaw = math.radians(30)
    R = rot_z(yaw)
    v = R @ np.array([8.0, 0.0, 0.0])
    w = R @ np.array([0.0, 8.0 / 0.3, 0.0]) + np.array([0, 0, 0.4])
    cs = K.contact_from_wheel([0, 0, 0.3], R, v, w, 0.31)
    assert cs.vx == pytest.approx(8.0) and cs.vy == pytest.approx(0.0, abs=1e-12)
    assert cs.yaw_rate == pytest.approx(0.4)
    np.testing.assert_allclose(np.array(cs.rotation)[:, 0], [math.cos(yaw), math.sin(yaw), 0],
                               atol=1e-15)


def test_camber_is_right_hand_about_contact_x():
    g = math.radians(3)
    cs = K.contact_from_wheel([0, 0, 0.3], rot_x(g), [10.0, 0, 0], [0, 0, 0], 0.31)
    assert cs.gamma == pytest.approx(g)
    # the contact point lies below the centre along the wheel plane: y = r sin(g)
    assert cs.centre_to_contact[1] == pytest.approx(0.3 / math.cos(g) * math.sin(g))
    assert cs.centre_to_contact[2] == pytest.approx(-0.3)


def test_airborne_wheel_has_negative_penetration():
    cs = K.contact_from_wheel([0, 0, 0.5], np.eye(3), [1, 0, 0], [0, 0, 0], 0.31)
    assert cs.penetration == pytest.approx(-0.19)


def test_spin_axis_normal_to_road_is_refused():
    with pytest.raises(ValueError, match="normal to the road"):
        K.contact_from_wheel([0, 0, 0.3], rot_x(math.pi / 2), [1, 0, 0], [0, 0, 0], 0.31)


def test_rig_state_matches_kinematic_definition():
    cs = K.contact_from_slips(16.6, -0.2, math.radians(5), 0.0, 4000.0, 0.3)
    kappa, alpha = K.kinematic_slips(cs.vx, cs.vy, cs.slip_velocity_x(0.3))
    assert kappa == pytest.approx(-0.2) and alpha == pytest.approx(math.radians(5))
