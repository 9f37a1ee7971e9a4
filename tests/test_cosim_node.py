"""tire_node in lock-step (co-simulation) as a process: no /clock needed, first input served,
outputs equal to the offline message path to the bit, a missing wheel on /diagnostics."""
import time

import pytest

from .ros_harness import RosTest, rclpy  # noqa: F401  (skips without rclpy)
from .test_cosim_grid import T0, WHEELS, make, state

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import deserialize_message  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture
def ros():
    r = RosTest()
    yield r
    r.close()


def _start(ros):
    ros.start("-p", "mode:=lockstep", "-p", "use_sim_time:=true",
              "-p", f"wheels:=[{','.join(WHEELS)}]", "-p", "input_reliability:=reliable",
              "-p", "input_timeout_s:=0.3")
    pubs = {w: ros.node.create_publisher(Odometry, f"wheels/{w}/state", RELIABLE)
            for w in WHEELS}
    got = {w: {} for w in WHEELS}
    for w in WHEELS:
        ros.node.create_subscription(
            WrenchStamped, f"wheels/{w}/wrench",
            lambda m, w=w: got[w].__setitem__(
                m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, m), RELIABLE)
    ros.spin_until(lambda: all(p.get_subscription_count() for p in pubs.values()), 20,
                   "discovery")
    ros.spin_until(lambda: all(ros.node.count_publishers(f"wheels/{w}/wrench")
                               for w in WHEELS), 20, "node publishers")
    time.sleep(0.3)      # the node's subscriptions to our publishers, matched both ways
    return pubs, got


def test_lockstep_node_equals_offline_without_clock(ros):
    pubs, got = _start(ros)
    clock = ros.node.create_publisher(Clock, "/clock", RELIABLE)
    offline = make("lockstep")
    n = 40
    for k in range(n):
        stamp = T0 + k * 10**6
        if k % 3 == 1:            # /clock, when there is one, plays no part, in any order
            c = Clock()
            c.clock.sec, c.clock.nanosec = divmod(stamp + (10**9 if k % 2 else -10**9), 10**9)
            clock.publish(c)
        for w in WHEELS:
            raw = state(w, k)
            pubs[w].publish(deserialize_message(raw, Odometry))
            offline.on_state(w, raw, None)
        assert offline.advance_lockstep() == 1
        expected = {w: deserialize_message(enc["wrench"], WrenchStamped)
                    for w, enc in offline.encoded_outputs()}
        ros.spin_until(lambda: all(stamp in got[w] for w in WHEELS), 10,
                       f"outputs of step {k} (first input served: k = 0)")
        for w in WHEELS:
            m, e = got[w][stamp].wrench, expected[w].wrench
            assert (m.force.x, m.force.y, m.force.z, m.torque.x, m.torque.y, m.torque.z) == \
                (e.force.x, e.force.y, e.force.z, e.torque.x, e.torque.y, e.torque.z)
    assert all(len(got[w]) == n for w in WHEELS)     # one output per step, none early


def test_lockstep_missing_wheel_on_diagnostics(ros):
    pubs, got = _start(ros)
    diags = []
    ros.node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, RELIABLE)
    for w in WHEELS:
        pubs[w].publish(deserialize_message(state(w, 0), Odometry))
    ros.spin_until(lambda: all(T0 in got[w] for w in WHEELS), 10, "first outputs")
    pubs["front_left"].publish(deserialize_message(state("front_left", 1), Odometry))

    def waiting():
        for arr in diags:
            for st in arr.status:
                if st.name == "tire_model: front_right" and st.level == DiagnosticStatus.ERROR \
                        and "lock-step waits" in st.message:
                    return st
        return None
    ros.spin_until(lambda: waiting() is not None, 10, "diagnostics naming the missing wheel")
    assert T0 + 10**6 not in got["front_left"]            # not stepped, never guessed
