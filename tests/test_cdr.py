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


def random_odometry(rng, frame, child):
    """An Odometry with these frames and random stamp, pose, covariance and twist."""
    m = Odometry()
    m.header.stamp.sec, m.header.stamp.nanosec = rng.randint(-5, 2**31 - 1), rng.randint(0, 999999999)
    m.header.frame_id, m.child_frame_id = frame, child
    p, q = m.pose.pose.position, m.pose.pose.orientation
    p.x, p.y, p.z = (rng.uniform(-1e3, 1e3) for _ in range(3))
    q.x, q.y, q.z, q.w = (rng.uniform(-1, 1) for _ in range(4))
    m.pose.covariance = [rng.random() for _ in range(36)]
    t = m.twist.twist
    t.linear.x, t.linear.y, t.linear.z = (rng.uniform(-50, 50) for _ in range(3))
    t.angular.x, t.angular.y, t.angular.z = (rng.uniform(-200, 200) for _ in range(3))
    return m


def test_odometry_decodes_like_rclpy():
    rng = random.Random(5)
    for i in range(300):
        m = random_odometry(rng, "o" * rng.randint(0, 9), "wheel_" * rng.randint(0, 3))
        p, q, t = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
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


def test_fixed_odometry_layout_reads_what_rclpy_wrote():
    """The node's fast path: for its own frame names, the stamp and the 49 doubles from the
    pose on equal rclpy's fields; any other layout is left to the full decoder (None)."""
    rng = random.Random(11)
    for frame, child in (("odom", "front_left"), ("o", "w"), ("world_frame_x", "rear_right_1")):
        layout = cdr.OdometryLayout(frame, child)
        for _ in range(50):
            m = random_odometry(rng, frame, child)
            p, q, t = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
            stamp, v = layout.read(serialize_message(m))
            assert stamp == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
            assert list(v[:7]) == [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
            assert list(v[7:43]) == list(m.pose.covariance)
            assert list(v[43:]) == [t.linear.x, t.linear.y, t.linear.z,
                                    t.angular.x, t.angular.y, t.angular.z]
            for other in ((frame + "x", child), (frame, child[:-1] + "Z"), (frame, child + "_")):
                m.header.frame_id, m.child_frame_id = other
                assert layout.read(serialize_message(m)) is None, other
            m.header.frame_id, m.child_frame_id = frame, child
            raw = serialize_message(m)
            assert layout.read(raw[:-1]) is None
            assert layout.read(b"\x00\x00" + raw[2:]) is None        # big-endian header


def test_output_encoder_messages_decode_as_rclpy_messages():
    """One buffer for every wheel's three messages: each decodes with rclpy to the stamp,
    frame and values written, for any subset of wheels, and keeps the others as they were."""
    frames = [("front_left", "front_left_contact"), ("rr", "rr_contact"), ("w3", "w3_contact")]
    enc = cdr.OutputEncoder(frames, "t,a,b", 3)
    rng = random.Random(3)
    values = [[rng.uniform(-1e4, 1e4) for _ in range(15)] for _ in frames]
    import numpy as np
    enc.encode(np.array(values), np.array([0, 1, 2]), 1_700_000_000_123_456_789)
    enc.encode(np.array(values) * 2.0, np.array([1]), -3_000_000_001)    # only wheel 1 again
    for i, (frame, contact) in enumerate(frames):
        scale, stamp = (2.0, -3_000_000_001) if i == 1 else (1.0, 1_700_000_000_123_456_789)
        v = [x * scale for x in values[i]]
        sec, nsec = divmod(stamp, 10**9)
        for kind, name, data in ((0, frame, v[0:6]), (1, contact, v[6:12])):
            m = deserialize_message(enc.message(i, kind), WrenchStamped)
            assert (m.header.stamp.sec, m.header.stamp.nanosec) == (sec, nsec)
            assert m.header.frame_id == name
            w = m.wrench
            assert [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z] == data
        m = deserialize_message(enc.message(i, 2), Float64MultiArray)
        assert m.layout.dim[0].label == "t,a,b" and m.layout.dim[0].size == 3
        assert list(m.data) == v[12:15]
