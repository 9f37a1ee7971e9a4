"""tire_node as a process: equality with the offline core, parameters, bad input, shutdown."""
import math
import os
import signal
import time

import pytest

from .ros_harness import RosTest, rclpy  # noqa: F401  (skips without rclpy)

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rcl_interfaces.msg import Parameter as ParamMsg, ParameterType, ParameterValue  # noqa: E402
from rcl_interfaces.srv import GetParameters, SetParameters  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from std_msgs.msg import Float64MultiArray  # noqa: E402

from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from tire_model.ros import cdr  # noqa: E402
from tire_model import tire_properties  # noqa: E402
from tire_model.kinematics import upright_wheel_state  # noqa: E402
from tire_model import node_config  # noqa: E402
from tire_model.node_config import NodeConfig  # noqa: E402
from tire_model.ros.messages import MessagePath  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
# a hang guard for tire_node's start-up and discovery (loading the tyre model alone took
# 10.7 s at load 13): the waits on it are for conditions
START_S = 60


@pytest.fixture
def ros():
    r = RosTest()
    yield r
    r.close()


def wheel_state(t: float, side: int, frame: str):
    """A wheel rolling at 16.6 m/s with a sine slip angle and 5 % drive slip."""
    alpha = math.radians(8.0) * math.sin(2 * math.pi * t / 2.0)
    state = upright_wheel_state(16.6, alpha, 0.05, 0.3165 - 0.018, 0.305, 16.6 * t,
                                side * 0.8)
    stamp = (100 + int(t)) * 10**9 + int(round((t - int(t)) * 1e9))
    return deserialize_message(cdr.encode_odometry(stamp, "odom", frame, *state), Odometry)


def test_node_matches_offline_core(ros):
    wheels = ["front_left", "front_right"]
    ros.start("-p", "use_sim_time:=true", "-p", f"wheels:={wheels}".replace("'", ""),
              "-p", "input_reliability:=reliable", "-p", "rate_hz:=100.0")
    clock = ros.node.create_publisher(Clock, "/clock", RELIABLE)
    pubs = {w: ros.node.create_publisher(Odometry, f"wheels/{w}/state", RELIABLE)
            for w in wheels}
    got = {(w, k): {} for w in wheels for k in ("wrench", "contact_wrench", "slip")}

    def keep(w, kind):
        def cb(m):
            if kind == "slip":
                got[(w, kind)][round(m.data[0] * 1e9)] = m
            else:
                got[(w, kind)][m.header.stamp.sec * 10**9 + m.header.stamp.nanosec] = m
        return cb
    subs = []
    for w in wheels:
        subs += [ros.node.create_subscription(WrenchStamped, f"wheels/{w}/wrench",
                                              keep(w, "wrench"), RELIABLE),
                 ros.node.create_subscription(WrenchStamped, f"wheels/{w}/contact_wrench",
                                              keep(w, "contact_wrench"), RELIABLE),
                 ros.node.create_subscription(Float64MultiArray, f"wheels/{w}/slip",
                                              keep(w, "slip"), RELIABLE)]
    diags = []
    subs.append(ros.node.create_subscription(DiagnosticArray, "/diagnostics", diags.append,
                                             RELIABLE))
    ros.spin_until(lambda: all(p.get_subscription_count() for p in pubs.values())
                   and clock.get_subscription_count(), START_S, "discovery")
    # and every subscription of ours matched the node's publisher: an output (or the
    # diagnostics step 1 waits for while the clock walks) sent before would go to no one
    ros.spin_until(lambda: all(s.get_publisher_count() for s in subs), 20, "node publishers")
    n, dt = 150, 0.01
    msgs = {w: [wheel_state(k * dt, 1 if "left" in w else -1, w) for k in range(n + 1)]
            for w in wheels}
    t0 = 100 * 10**9

    def tick(t_ns):
        c = Clock()
        c.clock.sec, c.clock.nanosec = divmod(t_ns, 10**9)
        clock.publish(c)

    def walk(start, stop):       # 10 ms steps: /clock keeps only the newest message
        for t in range(start, stop + 1, 10**7):
            tick(t)
            ros.executor.spin_once(timeout_sec=0.005)

    def received(arr):
        return [int({v.key: v.value for v in s.values}["received"]) for s in arr.status]
    # 1. the node runs on our clock: its sim-time diagnostics timer answers
    walk(t0 - 4 * 10**9, t0 - 25 * 10**8)
    ros.spin_until(lambda: bool(diags), 10, "sim-time diagnostics")
    # 2. the inputs (all stamped >= t0, so nothing is stepped before t0), at a steady pace
    for k in range(n + 1):
        for w in wheels:
            pubs[w].publish(msgs[w][k])
        ros.executor.spin_once(timeout_sec=0.002)
    # 3. walk to t0 and check that the node received every sample
    del diags[:]
    walk(t0 - 24 * 10**8, t0)
    ros.spin_until(lambda: diags and received(diags[-1]) == [n + 1] * len(wheels), 10,
                   "diagnostics confirming every input")
    # 4. lock-step: one clock step, then wait for the outputs it produces. The node must
    # tick as soon as its clock reaches a tick time, however its executor dispatches timers
    # (rclpy's EventsExecutor can run a sim-time timer twice for one expiry and then skip the
    # next: the output came only when the clock moved again). rclpy takes /clock best effort,
    # so a lost clock message is sent again: the same time, never a later one
    for k in range(1, n + 1):
        stamp = t0 + k * 10**7
        deadline = time.monotonic() + 10
        tick(stamp)
        while not all(stamp in got[(w, "slip")] for w in wheels):
            assert time.monotonic() < deadline, f"no outputs at step {k} (the clock is at it)"
            for _ in range(20):
                ros.executor.spin_once(timeout_sec=0.005)
                if all(stamp in got[(w, "slip")] for w in wheels):
                    break
            else:
                tick(stamp)
    # offline: the same bytes through the node's own message path (tire_model.ros.messages)
    cfg = NodeConfig.from_values({"wheels": tuple(wheels), "rate_hz": 100.0})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    for w in wheels:
        for m in msgs[w]:
            assert path.on_state(w, serialize_message(m), t0) is not None
    path.advance_to(t0)
    worst = 0.0
    for k in range(1, n + 1):
        stamp = t0 + k * 10**7
        path.advance_to(stamp)
        expected = dict(path.encoded_outputs())
        assert set(expected) == set(wheels)
        for w in wheels:
            for kind, cls in (("wrench", WrenchStamped), ("contact_wrench", WrenchStamped)):
                e = deserialize_message(expected[w][kind], cls)
                m = got[(w, kind)][stamp]
                assert m.header.frame_id == e.header.frame_id
                f, t, ef, et = m.wrench.force, m.wrench.torque, e.wrench.force, e.wrench.torque
                for a, b in zip((f.x, f.y, f.z, t.x, t.y, t.z),
                                (ef.x, ef.y, ef.z, et.x, et.y, et.z)):
                    assert a == b          # the same path: equal to the bit
                    worst = max(worst, abs(a - b) / max(abs(b), 1e-9))
            e = deserialize_message(expected[w]["slip"], Float64MultiArray)
            assert list(got[(w, "slip")][stamp].data) == list(e.data)
    print(f"node vs offline core: {n} steps x {len(wheels)} wheels, worst relative "
          f"difference {worst:.3g}")
    fl = got[("front_left", "contact_wrench")][t0 + n * 10**7].wrench.force
    assert abs(fl.y) > 100.0 and fl.z > 1000.0      # a real, loaded, cornering tyre


def _serving(ros):
    """Wait until tire_node is built: its parameter services are found from the start of its
    construction, which takes seconds (the tyre model is loaded: 10.7 s at load 13), and answer
    only once it spins; its /diagnostics publisher is made last."""
    ros.spin_until(lambda: ros.node.count_publishers("/diagnostics") > 0, START_S,
                   "tire_node up")


def _get_params(ros, names):
    _serving(ros)
    cli = ros.node.create_client(GetParameters, "/tire_node/get_parameters")
    ros.spin_until(cli.service_is_ready, 20, "parameter service")
    fut = cli.call_async(GetParameters.Request(names=names))
    ros.spin_until(fut.done, 10, "get_parameters")
    return [v for v in fut.result().values]


def _set_param(ros, name, value):
    cli = ros.node.create_client(SetParameters, "/tire_node/set_parameters")
    ros.spin_until(cli.service_is_ready, 20, "parameter service")
    if isinstance(value, str):
        pv = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
    else:
        pv = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
    fut = cli.call_async(SetParameters.Request(parameters=[ParamMsg(name=name, value=pv)]))
    ros.spin_until(fut.done, 10, "set_parameters")
    return fut.result().results[0]


def test_parameters_from_yaml_and_command_line(ros):
    ros.start("--params-file", os.path.join(ROOT, "config", "car4.yaml"),
              "-p", "friction_scale:=0.8", "-p", "rate_hz:=250.0")
    vals = _get_params(ros, ["friction_scale", "rate_hz", "wheels", "rear_right.side", "model"])
    assert vals[0].double_value == 0.8 and vals[1].double_value == 250.0
    assert list(vals[2].string_array_value) == ["front_left", "front_right", "rear_left",
                                                "rear_right"]
    assert vals[3].string_value == "right" and vals[4].string_value == "transient"
    ok = _set_param(ros, "friction_scale", 0.9)
    assert ok.successful
    bad = _set_param(ros, "friction_scale", -1.0)
    assert not bad.successful and "friction_scale" in bad.reason
    bad = _set_param(ros, "model", "bogus")
    assert not bad.successful and "model" in bad.reason
    bad = _set_param(ros, "substep_s", 0.01)
    assert not bad.successful          # read-only


@pytest.mark.parametrize("args,message", [
    (["-p", "rate_hz:=500"], "parameter 'rate_hz'"),
    (["-p", "model:=magic"], "parameter 'model' is 'magic'"),
    (["-p", "rate_hz:=0.0"], "parameter 'rate_hz'"),
])
def test_invalid_parameters_refused_at_startup(ros, args, message):
    proc = ros.start(*args)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 1 and message in out and "Traceback" not in out


def test_broken_tir_stops_startup(ros, tmp_path):
    bad = tmp_path / "broken.tir"
    bad.write_text(open(tire_properties.shipped_file("default_car.tir")).read()
                   .replace("PKY1 ", "PKYONE "))
    proc = ros.start("-p", f"front_left.tir:={bad}")
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 1
    assert f"{bad}: missing required keys (1): PKY1" in out and "Traceback" not in out


def test_bad_input_is_rejected_and_reported(ros):
    ros.start("-p", "wheels:=[front_left]", "-p", "input_reliability:=reliable")
    pub = ros.node.create_publisher(Odometry, "wheels/front_left/state", RELIABLE)
    diags = []
    ros.node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, RELIABLE)
    ros.spin_until(lambda: pub.get_subscription_count() > 0, START_S, "discovery")
    now = time.time()
    good = wheel_state(0.0, 1, "front_left")
    good.header.stamp.sec, good.header.stamp.nanosec = int(now), 0
    bad_nan = wheel_state(0.0, 1, "front_left")
    bad_nan.twist.twist.linear.x = float("nan")
    bad_frame = wheel_state(0.0, 1, "front_left")
    bad_frame.header.frame_id = "map"
    bad_quat = wheel_state(0.0, 1, "front_left")
    bad_quat.pose.pose.orientation.w = 2.0
    for m in (bad_nan, bad_frame, bad_quat, good):
        pub.publish(m)

    def reported():
        for arr in diags:
            for st in arr.status:
                vals = {kv.key: kv.value for kv in st.values}
                if st.name == "tire_model: front_left" and vals.get("rejected") == "3":
                    return st
        return None
    ros.spin_until(lambda: reported() is not None, 15, "diagnostics with 3 rejected inputs")
    st = reported()
    assert st.level >= DiagnosticStatus.WARN and "rejected" in st.message
    assert ros.proc.poll() is None                  # still alive


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_clean_shutdown(ros, sig):
    proc = ros.start()
    ros.spin_until(lambda: ros.node.count_publishers("/diagnostics") > 0, START_S, "node up")
    proc.send_signal(sig)
    out, _ = proc.communicate(timeout=15)
    assert proc.returncode == 0, out
    assert "Traceback" not in out


def test_mf62_file_in_the_node(ros):
    from .conftest import shared_path
    tir = shared_path("tir", "MagicFormula62_Parameters.tir")
    ros.start("-p", "wheels:=[front_left]", "-p", "input_reliability:=reliable",
              "-p", f"front_left.tir:={tir}", "-p", "front_left.pressure:=240000.0")
    pub = ros.node.create_publisher(Odometry, "wheels/front_left/state", RELIABLE)
    got = []
    ros.node.create_subscription(WrenchStamped, "wheels/front_left/contact_wrench",
                                 got.append, RELIABLE)
    ros.spin_until(lambda: pub.get_subscription_count() > 0, START_S, "discovery")
    time.sleep(0.3)
    t0 = time.time()
    while not got:
        assert time.time() - t0 < 15, "no wrench from the MF 6.2 tyre"
        m = wheel_state(0.3, 1, "front_left")
        m.pose.pose.position.z = 0.38     # the 6.2 tyre: R0 0.3943 m, 14 mm deflection
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(time.time_ns(), 10**9)
        pub.publish(m)
        ros.executor.spin_once(timeout_sec=0.02)
    f = got[-1].wrench.force
    assert f.z > 1000.0 and math.isfinite(f.y)


def test_prescribed_load_from_the_load_topic(ros):
    ros.start("-p", "wheels:=[front_left]", "-p", "input_reliability:=reliable",
              "-p", "load_source:=topic")
    state = ros.node.create_publisher(Odometry, "wheels/front_left/state", RELIABLE)
    load = ros.node.create_publisher(WrenchStamped, "wheels/front_left/load", RELIABLE)
    got = []
    ros.node.create_subscription(WrenchStamped, "wheels/front_left/contact_wrench",
                                 got.append, RELIABLE)
    ros.spin_until(lambda: state.get_subscription_count() and load.get_subscription_count(),
                   START_S, "discovery")
    time.sleep(0.3)
    t0 = time.time()
    # the first output of a wheel is its zero-length first step (undeflected tyre, Fy 0):
    # keep driving until the loaded tyre has rolled for a few steps
    while sum(m.wrench.force.z == 5000.0 for m in got) < 5:
        assert time.time() - t0 < 15, f"no wrench with the prescribed load ({got[-1:]})"
        m = WrenchStamped()
        m.header.frame_id = "front_left_contact"
        m.wrench.force.z = 5000.0
        load.publish(m)
        s = wheel_state(0.3, 1, "front_left")
        s.header.stamp.sec, s.header.stamp.nanosec = divmod(time.time_ns(), 10**9)
        state.publish(s)
        ros.executor.spin_once(timeout_sec=0.02)
    assert abs(got[-1].wrench.force.y) > 100.0        # a loaded, slipping tyre
