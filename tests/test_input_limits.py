"""Hostile wheel inputs through the node's message path, offline (README "Input limits").

Each case is one message a hostile or broken publisher could send. The truth asserted is
physical: nothing the model publishes is ever NaN or infinite, and valid input that follows
is served as if the bad message had never come (compared with a run that never saw it).
"""
import math

import pytest

from tire_model import node_config
from tire_model.kinematics import upright_wheel_state
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath
from tire_model.tire_grid import LIMITS, TireGrid, sample_from_wheel_state
from tire_model.transient import Tire

MS = 1_000_000
T0 = 100 * 10**9


def state(t_ns, wheel="front_left", *, lin=None, quat=None, pos=None, frame="odom"):
    # the slip angle varies with the stamp (3 deg +- 2 deg, period 0.2 s), so a run that held
    # an old sample instead of using the new ones cannot equal the clean run
    alpha = math.radians(3.0 + 2.0 * math.sin(2 * math.pi * (t_ns - T0) * 1e-9 / 0.2))
    p, q, v, w = upright_wheel_state(16.6, alpha, 0.02, 0.30, 0.305)
    return cdr.encode_odometry(t_ns, frame, wheel, pos or p, quat or q, lin or v, w)


def make_path(**values):
    cfg = NodeConfig.from_values({"wheels": ("front_left",), **values})
    return MessagePath(cfg, node_config.load_tires(cfg))


def drive(path, bad=(), until_ms=400):
    """Valid states every 10 ms from T0, ticks every 10 ms; ``bad`` (t_ms, bytes) injected."""
    bad = dict(bad)
    outputs = []
    for k in range(until_ms // 10 + 1):
        t = T0 + k * 10 * MS
        path.on_state("front_left", state(t), t)
        if k * 10 in bad:
            path.on_state("front_left", bad[k * 10], t)
        path.advance_to(t)
        outputs.extend(enc for _, enc in path.encoded_outputs())
    return outputs


def finite_outputs(outputs):
    for enc in outputs:
        for kind in ("wrench", "contact_wrench"):
            _, _, force, torque = cdr.decode_wrench_stamped(enc[kind])
            assert all(math.isfinite(v) for v in (*force, *torque)), enc[kind]


CASES = {
    # kind of rejection: the message (sent at t = 100.2 s)
    "speed": lambda t: state(t, lin=(1e300, 0.0, 0.0)),
    "inclination": lambda t: state(t, quat=(math.sin(math.pi / 4 - 2.5e-9), 0.0, 0.0,
                                            math.cos(math.pi / 4 - 2.5e-9))),
    "position": lambda t: state(t, pos=(0.0, 0.0, -1.797e308)),
    "spin": lambda t: cdr.encode_odometry(t, "odom", "front_left", (0, 0, 0.3), (0, 0, 0, 1),
                                          (16.6, 0, 0), (0, 1e6, 0)),
    "non_finite": lambda t: state(t, lin=(math.nan, 0.0, 0.0)),
    "quaternion": lambda t: state(t, quat=(0.0, 0.0, 0.0, 2.0)),
    "frame_id": lambda t: state(t, frame="map"),
    "child_frame_id": lambda t: state(t, wheel="rear_left"),
    "stamp_ahead": lambda t: state(t + 11 * 10**9),
    "undecodable": lambda t: b"\x00\x01\x00\x00" + b"\xff" * 7,
}


@pytest.mark.parametrize("kind", sorted(CASES))
def test_each_hostile_state_is_rejected_counted_and_harmless(kind):
    clean = drive(make_path())
    path = make_path()
    hostile = drive(path, bad=[(200, CASES[kind](T0 + 200 * MS))])
    st = path.stats["front_left"]
    assert st.rejected == {kind: 1}, st.rejected
    finite_outputs(hostile)
    assert hostile == clean            # bit for bit: the bad message changed nothing
    level, message, values = path.status("front_left", T0 + 400 * MS)
    assert level == 1 and kind in message and values[f"rejected_{kind}"] == 1


def test_spin_axis_5e_9_rad_from_vertical_is_an_inclination_not_a_crash():
    # the case that raised ZeroDivisionError in the kinematics: rotation about x by
    # pi/2 - 5e-9 puts the spin axis (wheel y) 5e-9 rad from the road normal
    a = math.pi / 2 - 5e-9
    quat = (math.sin(a / 2), 0.0, 0.0, math.cos(a / 2))
    path = make_path()
    assert path.on_state("front_left", state(T0, quat=quat), T0) is None
    assert path.stats["front_left"].rejected == {"inclination": 1}


def test_inclination_limit_is_the_angle_between_spin_axis_and_road():
    for deg, ok in ((59.9, True), (60.1, False)):
        g = math.radians(deg)            # camber g: spin axis tilted g out of the road plane
        quat = (math.sin(g / 2), 0.0, 0.0, math.cos(g / 2))
        path = make_path()
        accepted = path.on_state("front_left", state(T0, quat=quat), T0) is not None
        assert accepted == ok, deg


def test_future_stamps_cannot_crowd_out_valid_samples():
    """256 states stamped far ahead, then a clock jump: the valid stream is still served."""
    path = make_path()
    clean = drive(make_path())
    # while the model clock is not running yet, the lead limit cannot apply: these are
    # buffered, and must not push out valid samples later
    for i in range(256):
        path.on_state("front_left", state(T0 + 10**15 + i * MS), None)
    hostile = drive(path)
    assert hostile == clean
    jump = T0 + 5 * 10**9                 # forward beyond max_catchup_s: a reset
    for k in range(30):
        t = jump + k * 10 * MS
        path.on_state("front_left", state(t), t)
        assert path.advance_to(t) != 0 or k == 0
    assert path.grid.wheels["front_left"].output is not None
    assert not path.grid.is_stale("front_left", jump + 290 * MS)


def test_stale_means_no_recent_sample_at_or_before_now():
    path = make_path()
    drive(path, until_ms=100)
    path.on_state("front_left", state(T0 + 5 * 10**9), T0 + 100 * MS)     # 4.9 s ahead
    now = T0 + 900 * MS                  # 0.8 s after the last valid sample
    assert path.grid.is_stale("front_left", now)
    level, message, _ = path.status("front_left", now)
    assert "stale input" in message


def test_prescribed_load_limits():
    path = make_path(load_source="topic")
    fnomin = path.tir["front_left"].FNOMIN
    for fz, ok in ((1e300, False), (-1.0, False), (math.inf, False), (math.nan, False),
                   (LIMITS.load_fnomin * fnomin * 1.01, False), (0.0, True), (4000.0, True)):
        raw = cdr.encode_wrench_stamped(T0, "front_left_contact", (0, 0, fz), (0, 0, 0))
        assert path.on_load("front_left", raw) == ok, fz
    assert path.stats["front_left"].rejected["load"] == 5


def test_a_saturating_load_is_forgotten_once_valid_loads_resume():
    """After a rejected 1e300 N load, the next valid load is served at once."""
    runs = []
    for bad in (False, True):
        path = make_path(load_source="topic")
        out = []
        for k in range(41):
            t = T0 + k * 10 * MS
            if bad and k == 10:
                path.on_load("front_left", cdr.encode_wrench_stamped(t, "c", (0, 0, 1e300),
                                                                     (0, 0, 0)))
            path.on_load("front_left", cdr.encode_wrench_stamped(t, "c", (0, 0, 4000.0),
                                                                 (0, 0, 0)))
            path.on_state("front_left", state(t), t)
            path.advance_to(t)
            out.extend(enc for _, enc in path.encoded_outputs())
        runs.append(out)
    assert runs[0] == runs[1]


def test_non_finite_tyre_state_resets_the_tyre(default_params):
    """If a step ever produced NaN, the tyre restarts undeflected and it is counted."""
    grid = TireGrid({"w": Tire(default_params)}, 0.001)
    good = sample_from_wheel_state(0, (0, 0, 0.30), (0, 0, 0, 1), (15.0, 0.0, 0.0),
                                   (0, 15.0 / 0.305, 0), 0.3165)
    grid.add_sample("w", good)
    grid.advance_to(0)
    grid.advance_to(10 * MS)
    assert grid.wheels["w"].output is not None
    grid.wheels["w"].tire.state.u = math.nan       # as a numerical blow-up would leave it
    grid.advance_to(11 * MS)
    ch = grid.wheels["w"]
    assert ch.model_resets == 1 and ch.output is None
    grid.advance_to(20 * MS)                       # stepping on from undeflected
    assert ch.output is not None and math.isfinite(ch.output.fy)


def test_a_wheel_centre_below_the_road_surface_is_rejected():
    path = make_path()
    for z, ok in ((0.001, True), (-0.001, False), (-0.3, False)):
        assert (path.on_state("front_left", state(T0, pos=(0.0, 0.0, z)), T0) is not None) == ok
    assert path.stats["front_left"].rejected == {"position": 2}


def test_a_huge_frame_id_is_not_kept_in_the_diagnostics():
    path = make_path()
    path.on_state("front_left", state(T0, frame="x" * 10_000_000), T0)
    _, message, _ = path.status("front_left", T0)
    assert len(message) < 500 and "10000000 characters" in message

@pytest.mark.parametrize("name, ok", [
    ("front_left", True), ("_fl", True), ("a__b", True), ("W2", True),
    ("fl-1", False), ("9fl", False), ("a~b", False), ("front left", False), ("", False)])
def test_a_wheel_name_is_accepted_exactly_when_its_topics_are_valid(name, ok):
    """A wheel name the node could not subscribe with (wheels/<w>/state) is a ConfigError
    naming the parameter, not a traceback at start-up; rclpy's validator is the truth."""
    try:
        from rclpy.validate_topic_name import validate_topic_name
    except ImportError:
        validate_topic_name = None
    if validate_topic_name is not None and name:
        if ok:
            validate_topic_name(f"wheels/{name}/state")
        else:
            with pytest.raises(Exception):
                validate_topic_name(f"wheels/{name}/state")
    if ok:
        NodeConfig.from_values({"wheels": (name,)})
    else:
        with pytest.raises(node_config.ConfigError, match="'wheels'"):
            NodeConfig.from_values({"wheels": (name,)})
