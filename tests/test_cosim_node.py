"""tire_node in lock-step (co-simulation) as a process: no /clock needed, first input served,
outputs equal to the offline message path to the bit, a missing wheel on /diagnostics.

Each test first makes sure the node's outputs reach it (``_served``): a DDS writer drops
what it publishes before it has matched a reader, and a test sees only its readers' side
of the match; a fixed sleep for the node's side failed under load (no outputs of the
first step)."""
import time

import pytest

from .ros_harness import RosTest, rclpy  # noqa: F401  (skips without rclpy)
from .test_cosim_grid import MS, T0, WHEELS, make, state

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import deserialize_message  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
PROBE_K = 100_000          # the probe run's steps: 100 s after the tests' own (T0 + k ms)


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
    ros.spin_until(lambda: all(p.get_subscription_count() for p in pubs.values()), 60,
                   "discovery")
    _served(ros, pubs, got)
    return pubs, got


def _served(ros, pubs, got):
    """Until the node's output writers have matched our readers: a probe run, stamped after
    the test's steps, one step at a time until a step's outputs reach us on every wheel
    (each writer delivers in order, so nothing of the probe is still on its way). The
    test's first input, stamped before the probe's, then restarts the run (README
    "Co-simulation"): undeflected tyres, no buffered input, its first input served."""
    deadline = time.monotonic() + 60          # hang guard: discovery on a loaded machine
    k = PROBE_K
    while True:
        for w in WHEELS:
            pubs[w].publish(deserialize_message(state(w, k), Odometry))
        stamp = T0 + k * MS
        step = time.monotonic() + 0.5
        while time.monotonic() < step and not all(stamp in got[w] for w in WHEELS):
            ros.executor.spin_once(timeout_sec=0.01)
        if all(stamp in got[w] for w in WHEELS):
            break
        assert ros.proc.poll() is None, f"tire_node exited:\n{ros.proc.stdout.read()}"
        assert time.monotonic() < deadline, \
            f"the node's outputs did not reach the test ({k - PROBE_K + 1} probe steps)"
        k += 1
    for w in WHEELS:
        got[w].clear()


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
    assert {kv.key: kv.value for kv in waiting().values}["model_time"] == str(T0)
    assert T0 + 10**6 not in got["front_left"]            # not stepped, never guessed
