"""The two published wrenches of one wheel, read as a subscriber reads them, against
rigid-body statics and the README's signs; and the load from the deflection.

An upright, unyawed wheel (identity orientation): its wheel frame and its contact frame have
the same axes (x forward, y left, z up), so
- ``wrench`` and ``contact_wrench`` carry the same force;
- ``wrench`` is about the wheel centre, ``contact_wrench`` about the contact point C, the
  point of the road straight below the centre, r = C - centre = (0, 0, -h): the moment
  transfer M_centre = M_C + r x F;
- README "Frames and signs": alpha > 0 (V_y > 0) gives Fy < 0 and Mz > 0 near zero slip; My
  < 0 rolling forward (rolling resistance);
- README load_source ``deflection`` (MF 5.2): Fz = VERTICAL_STIFFNESS (R0 - h) +
  VERTICAL_DAMPING x (the penetration rate, -v_z): default_car.tir 220000 N/m, 300 N s/m,
  R0 0.3165 m.
"""
import pytest

from tire_model import node_config
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath

pytest.importorskip("rclpy", reason="rclpy not installed: run scripts/test.sh")
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from rclpy.serialization import deserialize_message  # noqa: E402

H = 0.30
T0 = 10**9


def _run(vz):
    cfg = NodeConfig.from_values({"wheels": ("front_left",)})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    p = path.tir["front_left"]
    assert (p.VERTICAL_STIFFNESS, p.VERTICAL_DAMPING, p.UNLOADED_RADIUS) == (220000.0, 300.0,
                                                                            0.3165)
    for k in range(30):
        t = T0 + k * 10**7
        raw = cdr.encode_odometry(t, "odom", "front_left", (0.1 * k, 0.0, H), (0.0, 0.0, 0.0, 1.0),
                                  (10.0, 0.2, vz), (0.0, 10.0 / 0.31, 0.0))
        path.on_state("front_left", raw, t)
        path.advance_to(t)
    out = {}
    for _, kind, raw in path.outputs():
        if kind != "slip":
            m = deserialize_message(raw, WrenchStamped)
            f, tq = m.wrench.force, m.wrench.torque
            out[kind] = ((f.x, f.y, f.z), (tq.x, tq.y, tq.z))
    return out


@pytest.mark.parametrize("vz", [0.0, -0.1])
def test_the_load_from_the_deflection_and_its_rate(vz):
    (fx, fy, fz), _ = _run(vz)["contact_wrench"]
    assert fz == pytest.approx(220000.0 * (0.3165 - H) + 300.0 * (-vz), rel=1e-9)


def test_contact_moments_have_the_documented_signs():
    (fx, fy, fz), (mx, my, mz) = _run(0.0)["contact_wrench"]
    assert fy < 0.0 and mz > 0.0 and my < 0.0
    assert abs(mz) > abs(mx)


def test_the_wheel_centre_wrench_is_the_contact_wrench_moved_to_the_centre():
    out = _run(0.0)
    fc, mc = out["contact_wrench"]
    fw, mw = out["wrench"]
    assert fw == pytest.approx(fc, rel=1e-12, abs=1e-9)
    rx, ry, rz = 0.0, 0.0, -H
    fx, fy, fz = fc
    transfer = (ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx)
    assert mw == pytest.approx(tuple(m + d for m, d in zip(mc, transfer)), rel=1e-9, abs=1e-9)
    assert abs(transfer[0]) > 100.0 and abs(transfer[1]) > 100.0   # a test that can fail


def test_a_stamp_before_the_epoch_decodes_signed():
    """builtin_interfaces/Time: sec is an int32 (a stamp before 1970 is negative)."""
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message
    m = Odometry()
    m.header.stamp.sec, m.header.stamp.nanosec = -2, 5
    m.header.frame_id, m.child_frame_id = "odom", "front_left"
    assert cdr.decode_odometry(serialize_message(m))[0] == -2 * 10**9 + 5
    assert cdr.OdometryLayout("odom", "front_left").read(serialize_message(m))[0] == -2 * 10**9 + 5
