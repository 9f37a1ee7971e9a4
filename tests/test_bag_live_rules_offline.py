"""The rules of ``tire-bag record`` / ``play`` that need no running graph, by the README:

- record counts lost messages by gaps in the publisher's sequence numbers (every DDS
  writer numbers its samples 1, 2, 3, ...), checked while a topic has one publisher; a
  number that goes back is a new writer;
- record subscribes reliable when every publisher is reliable, transient local when every
  one is, queue 10000;
- play's ``--wait-for`` names a node by name or by /namespace/name;
- play reads a message's ``header.stamp`` from its CDR bytes, either byte order (the CDR
  encapsulation header: 0x0001 little endian, 0x0000 big endian; then int32 sec, uint32
  nanosec).
"""
import struct
from types import SimpleNamespace

import pytest

from tire_model.ros import bag_live


def _topic():
    return bag_live._Topic("/wheels/front_left/state", "nav_msgs/msg/Odometry")


def test_sequence_gaps_are_the_numbers_skipped():
    t = _topic()
    for seq in (1, 2, 3, 5, 6, 10, 11):          # 4 and 7, 8, 9 never came
        t.count_sequence(seq, 1)
    assert t.gaps == 4 and t.seq_unchecked == 0


def test_a_sequence_that_goes_back_is_a_new_writer():
    t = _topic()
    for seq in (7, 8, 9, 1, 2, 3):                 # the node restarted: no loss
        t.count_sequence(seq, 1)
    assert t.gaps == 0


def test_sequences_unchecked_while_two_publishers_write():
    """Two writers interleave their own numbers: nothing is counted as lost, and the check
    starts afresh when one publisher is left (no gap against a number of the other)."""
    t = _topic()
    t.count_sequence(1, 1)
    for seq in (2, 1, 3, 2, 4):
        t.count_sequence(seq, 2)
    for seq in (40, 41, 43):                        # one publisher again: 42 lost
        t.count_sequence(seq, 1)
    assert t.gaps == 1 and t.seq_unchecked == 5
    t.count_sequence(None, 1)                      # no number given: not checked
    t.count_sequence(50, 1)
    assert t.gaps == 1 and t.seq_unchecked == 6


def _pubs(*kinds):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    return [SimpleNamespace(qos_profile=QoSProfile(
        depth=10, reliability=ReliabilityPolicy.RELIABLE if "r" in k
        else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if "l" in k
        else DurabilityPolicy.VOLATILE)) for k in kinds]


@pytest.mark.parametrize("kinds, reliable, latched", [
    (("r",), True, False), (("r", "r"), True, False), (("r", "b"), False, False),
    (("b",), False, False), (("rl", "rl"), True, True), (("rl", "r"), True, False),
    (("bl",), False, True), ((), False, False)])
def test_record_qos_follows_every_publisher(kinds, reliable, latched):
    rclpy_qos = pytest.importorskip("rclpy.qos", reason="the ros extra (rclpy)")
    q = bag_live.subscription_qos(_pubs(*kinds))
    assert (q.reliability == rclpy_qos.ReliabilityPolicy.RELIABLE) == reliable
    assert (q.durability == rclpy_qos.DurabilityPolicy.TRANSIENT_LOCAL) == latched
    assert q.history == rclpy_qos.HistoryPolicy.KEEP_LAST and q.depth == 10000


@pytest.mark.parametrize("ns, name, asked, match", [
    ("/", "tire_node", "tire_node", True), ("/", "tire_node", "/tire_node", True),
    ("/car", "tire_node", "tire_node", True), ("/car", "tire_node", "/car/tire_node", True),
    ("/car", "tire_node", "/tire_node", False), ("/", "tire_node", "/car/tire_node", False),
    ("/car", "tire_node2", "tire_node", False), ("/car", "my_tire_node", "tire_node", False),
    ("/car/", "tire_node", "/car/tire_node", True)])
def test_wait_for_names_a_node_or_its_full_name(ns, name, asked, match):
    info = SimpleNamespace(node_namespace=ns, node_name=name)
    assert bag_live._matches(info, asked) is match


@pytest.mark.parametrize("sec, nsec", [(100, 999_999_999), (0, 1), (-3, 5), (2**31 - 1, 7)])
def test_header_stamp_from_cdr_either_byte_order(sec, nsec):
    le = b"\x00\x01\x00\x00" + struct.pack("<iI", sec, nsec) + b"\x05\x00\x00\x00odom\x00"
    be = b"\x00\x00\x00\x00" + struct.pack(">iI", sec, nsec) + b"\x00\x00\x00\x05odom\x00"
    want = sec * 1_000_000_000 + nsec
    assert bag_live._stamp_ns(le) == want == bag_live._stamp_ns(be)
