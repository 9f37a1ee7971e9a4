"""No single wheel-state or load message may kill, poison or freeze a running tire_node.

A publisher sends valid states and loads for two wheels at 100 Hz and, in between, every
hostile case of README "Input limits" plus raw garbage. The node must stay alive, publish
only finite numbers, serve each wheel again within one input timeout once valid input
resumes, and name every rejection's reason on /diagnostics.
"""
import math
import random
import time

import pytest

from .ros_harness import RosTest, rclpy  # noqa: F401  (skips without rclpy)

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402

from tire_model.kinematics import upright_wheel_state  # noqa: E402
from tire_model.ros import cdr  # noqa: E402

RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
WHEELS = ("front_left", "front_right")
TIMEOUT_S = 0.5


def state(wheel, t_ns, *, lin=None, quat=None, pos=None, ang=None, alpha_deg=3.0):
    p, q, v, w = upright_wheel_state(16.6, math.radians(alpha_deg), 0.02, 0.30, 0.305)
    return cdr.encode_odometry(t_ns, "odom", wheel, pos or p, quat or q, lin or v, ang or w)


def load(fz, t_ns):
    return cdr.encode_wrench_stamped(t_ns, "contact", (0.0, 0.0, fz), (0.0, 0.0, 0.0))


def hostile_states(wheel, now_ns, rng):
    """(kind the node must report, serialized message) for one wheel."""
    a = math.pi / 2 - 5e-9
    yield "speed", state(wheel, now_ns, lin=(1e300, 0.0, 0.0))
    yield "inclination", state(wheel, now_ns, quat=(math.sin(a / 2), 0.0, 0.0, math.cos(a / 2)))
    yield "position", state(wheel, now_ns, pos=(0.0, 0.0, -1.797e308))
    yield "spin", state(wheel, now_ns, ang=(0.0, 1e12, 0.0))
    yield "non_finite", state(wheel, now_ns, lin=(math.inf, 0.0, 0.0))
    for i in range(256):
        yield "stamp_ahead", state(wheel, now_ns + 10**15 + i * 10**6)
    for _ in range(50):                          # garbage that is not an Odometry at all
        yield "undecodable", b"\x00\x01\x00\x00" + rng.randbytes(rng.randint(0, 400))


@pytest.fixture
def ros():
    r = RosTest()
    yield r
    r.close()


def test_hostile_inputs_never_kill_poison_or_freeze_the_node(ros):
    ros.start("-p", f"wheels:=[{','.join(WHEELS)}]", "-p", "input_reliability:=reliable",
              "-p", "load_source:=topic", "-p", f"input_timeout_s:={TIMEOUT_S}",
              "-p", "rate_hz:=100.0")
    node = ros.node
    states = {w: node.create_publisher(Odometry, f"wheels/{w}/state", RELIABLE) for w in WHEELS}
    loads = {w: node.create_publisher(WrenchStamped, f"wheels/{w}/load", RELIABLE)
             for w in WHEELS}
    # (model stamp [ns], force and torque): the node's model time runs on the system clock,
    # so "within one input timeout" is judged in it, not by when this process got to a message
    got = {w: [] for w in WHEELS}
    subs = [node.create_subscription(
        WrenchStamped, f"wheels/{w}/wrench",
        lambda m, w=w: got[w].append((m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, (
            m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
            m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z))), RELIABLE)
        for w in WHEELS]
    diags = []
    subs.append(node.create_subscription(DiagnosticArray, "/diagnostics", diags.append,
                                         RELIABLE))
    # both ways: the node reads our inputs, and we read its outputs (else its first outputs
    # go to no one)
    ros.spin_until(lambda: all(p.get_subscription_count() for p in (*states.values(),
                                                                    *loads.values()))
                   and all(s.get_publisher_count() for s in subs), 60, "discovery")
    rng = random.Random(15)

    def valid(seconds, wheels=WHEELS, alpha_deg=3.0):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            now = time.time_ns()
            for w in wheels:
                loads[w].publish(load(4000.0, now))
                states[w].publish(state(w, now, alpha_deg=alpha_deg))
            ros.executor.spin_once(timeout_sec=0.01)

    guard = time.monotonic() + 20               # a hang guard
    valid(1.0)
    while not all(got[w] for w in WHEELS):
        assert time.monotonic() < guard, "no wrench before the hostile inputs"
        valid(0.1)
    # the hostile burst, with no valid input in between: every wheel goes quiet
    # paced like a 2 kHz publisher: the node's input queue (depth 50, keep last) is meant to
    # keep only the newest of a burst, and every case here must reach it
    now = time.time_ns()
    for w in WHEELS:
        for i, (_, raw) in enumerate(hostile_states(w, now, rng)):
            states[w].publish(raw)
            if i % 10 == 9:
                time.sleep(0.005)
        for fz in (1e300, -5.0, math.nan):
            loads[w].publish(load(fz, now))
        loads[w].publish(b"\x00\x01\x00\x00\x07")
    quiet_end = time.monotonic() + 2 * TIMEOUT_S
    while time.monotonic() < quiet_end:
        ros.executor.spin_once(timeout_sec=0.01)
    assert ros.proc.poll() is None, "tire_node died on hostile input"
    # valid input resumes, at the opposite slip angle: each wheel is served again within one
    # input timeout. A stale wheel keeps publishing with its last sample, so only a changed
    # input shows that the new inputs are used: the lateral force must change sign.
    before = {w: got[w][-1][1][1] for w in WHEELS}
    resumed = time.time_ns()            # the stamps of the resumed inputs are later
    # the outputs of 3 input timeouts of model time after resuming, however late they come
    guard = time.monotonic() + 30
    valid(3 * TIMEOUT_S, alpha_deg=-3.0)
    while not all(got[w] and got[w][-1][0] > resumed + 3 * TIMEOUT_S * 1e9 for w in WHEELS):
        assert time.monotonic() < guard, "no outputs 3 input timeouts after resuming (hang)"
        valid(0.1, alpha_deg=-3.0)
    for w in WHEELS:
        after = [t for t, _ in got[w] if resumed < t <= resumed + 3 * TIMEOUT_S * 1e9]
        assert len(after) > 50, f"{w}: only {len(after)} wrenches after resuming"
        flipped = [t for t, f in got[w] if t > resumed and f[1] * before[w] < 0]
        assert flipped and flipped[0] - resumed <= TIMEOUT_S * 1e9, \
            f"{w} did not recover: the wrench does not follow the new inputs"
    for w in WHEELS:
        for _, values in got[w]:
            assert all(math.isfinite(v) for v in values), f"{w}: non-finite wrench {values}"
    # /diagnostics names every reason (1 Hz; diag_end is a hang guard)
    diag_end = time.monotonic() + 30.0
    wanted = {"speed", "inclination", "position", "spin", "non_finite", "stamp_ahead",
              "undecodable", "load"}

    def reasons():
        out = {}
        for arr in diags:
            for st in arr.status:
                vals = {kv.key: kv.value for kv in st.values}
                out[st.name] = {k[len("rejected_"):] for k in vals if k.startswith("rejected_")}
        return out
    while time.monotonic() < diag_end and not all(
            wanted <= reasons().get(f"tire_model: {w}", set()) for w in WHEELS):
        valid(0.2)
    for w in WHEELS:
        assert wanted <= reasons().get(f"tire_model: {w}", set()), reasons()
    assert ros.proc.poll() is None
