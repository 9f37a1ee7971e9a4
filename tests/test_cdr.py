"""The hand-written CDR codecs against rclpy's own serialization (the reference)."""
import math
import random

import pytest

from tire_model.ros import cdr

rclpy = pytest.importorskip("rclpy", reason="rclpy not installed: run scripts/test.sh")
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from std_msgs.msg import Float64MultiArray  # noqa: E402


def test_odometry_decodes_like_rclpy():
    rng = random.Random(5)
    for i in range(300):
        m = Odometry()
        m.header.stamp.sec, m.header.stamp.nanosec = rng.randint(-5, 2**31 - 1), rng.randint(0, 999999999)
        m.header.frame_id = "o" * rng.randint(0, 9)
        m.child_frame_id = "wheel_" * rng.randint(0, 3)
        p, q = m.pose.pose.position, m.pose.pose.orientation
        p.x, p.y, p.z = (rng.uniform(-1e3, 1e3) for _ in range(3))
        q.x, q.y, q.z, q.w = (rng.uniform(-1, 1) for _ in range(4))
        m.pose.covariance = [rng.random() for _ in range(36)]
        t = m.twist.twist
        t.linear.x, t.linear.y, t.linear.z = (rng.uniform(-50, 50) for _ in range(3))
        t.angular.x, t.angular.y, t.angular.z = (rng.uniform(-200, 200) for _ in range(3))
        if i == 7:
            t.linear.x = math.nan
        stamp, frame, child, pos, quat, lin, ang = cdr.decode_odometry(serialize_message(m))
        assert stamp == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
        assert (frame, child) == (m.header.frame_id, m.child_frame_id)
        assert pos == (p.x, p.y, p.z) and quat == (q.x, q.y, q.z, q.w)
        assert ang == (t.angular.x, t.angular.y, t.angular.z)
        assert lin[1:] == (t.linear.y, t.linear.z)
        assert lin[0] == t.linear.x or (math.isnan(lin[0]) and math.isnan(t.linear.x))


def test_odometry_encoder_deserializes_with_rclpy():
    raw = cdr.encode_odometry(5_000_000_123, "odom", "front_left", (1.0, 2.0, 0.3),
                              (0.0, 0.0, 0.1, 0.995), (16.0, -0.5, 0.0), (0.0, 52.0, 0.1))
    m = deserialize_message(raw, Odometry)
    assert (m.header.stamp.sec, m.header.stamp.nanosec) == (5, 123)
    assert (m.header.frame_id, m.child_frame_id) == ("odom", "front_left")
    assert m.pose.pose.position.z == 0.3 and m.pose.pose.orientation.w == 0.995
    assert m.twist.twist.linear.x == 16.0 and m.twist.twist.angular.y == 52.0
    assert cdr.decode_odometry(raw)[1:] == ("odom", "front_left", (1.0, 2.0, 0.3),
                                            (0.0, 0.0, 0.1, 0.995), (16.0, -0.5, 0.0),
                                            (0.0, 52.0, 0.1))


def test_encoders_deserialize_with_rclpy():
    for frame in ("", "fl", "front_left_contact"):
        raw = cdr.encode_wrench_stamped(123_456_789_012, frame, (1.5, -2.0, 3e4),
                                        (0.1, -0.2, 7.0))
        m = deserialize_message(raw, WrenchStamped)
        assert (m.header.stamp.sec, m.header.stamp.nanosec) == (123, 456_789_012)
        assert m.header.frame_id == frame
        assert (m.wrench.force.x, m.wrench.force.y, m.wrench.force.z) == (1.5, -2.0, 3e4)
        assert (m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z) == (0.1, -0.2, 7.0)
    for n in (0, 1, 15):
        values = [i * 0.25 - 1 for i in range(n)]
        m = deserialize_message(cdr.encode_float64_multiarray("t,a,b", values),
                                Float64MultiArray)
        assert list(m.data) == values and m.layout.dim[0].label == "t,a,b"
        assert (m.layout.dim[0].size, m.layout.dim[0].stride, m.layout.data_offset) == (n, n, 0)


@pytest.mark.parametrize("junk", [b"", b"\x00\x01\x00\x00", b"\x07\x07\x00\x00abcd",
                                  b"\x00\x01\x00\x00" + b"\x01" * 30])
def test_bad_bytes_raise(junk):
    with pytest.raises(cdr.CdrError):
        cdr.decode_odometry(junk)


def test_wrench_stamped_decodes_like_rclpy():
    rng = random.Random(7)
    for _ in range(200):
        m = WrenchStamped()
        m.header.stamp.sec, m.header.stamp.nanosec = rng.randint(0, 2**31 - 1), rng.randint(0, 999999999)
        m.header.frame_id = "c" * rng.randint(0, 12)
        f, t = m.wrench.force, m.wrench.torque
        f.x, f.y, f.z, t.x, t.y, t.z = (rng.uniform(-1e4, 1e4) for _ in range(6))
        stamp, frame, force, torque = cdr.decode_wrench_stamped(serialize_message(m))
        assert stamp == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
        assert frame == m.header.frame_id
        assert force == (f.x, f.y, f.z) and torque == (t.x, t.y, t.z)
    with pytest.raises(cdr.CdrError):
        cdr.decode_wrench_stamped(serialize_message(m)[:30])
