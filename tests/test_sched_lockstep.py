"""Lock-step restarts and the sample buffer's trimming (README "Co-simulation", tire_grid rules).

- "A wheel's sample stamped before its newest one is a restart of the client's simulation":
  the newest, not the oldest still buffered; and a sample stamped at the newest's stamp (a
  client that sends a step twice) is no restart;
- the substeps use the newest sample stamped <= their end; the ones before it are no longer
  needed, so a wheel fed one sample a substep for longer than the buffer holds (256) keeps
  every input: its outputs follow the newest input and nothing is dropped.
"""
import math

from tire_model import node_config
from tire_model.kinematics import upright_wheel_state
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath

MS = 1_000_000
T0 = 5_000 * MS
WHEELS = ("front_left", "front_right")


def state(w, k, v=15.0):
    st = upright_wheel_state(v, 0.01, 0.02, 0.3165 - 0.018, 0.305, 15.0 * k * 1e-3,
                             0.8 if "left" in w else -0.8)
    return cdr.encode_odometry(T0 + k * MS, "odom", w, *st)


def make(mode="lockstep"):
    cfg = NodeConfig.from_values({"wheels": WHEELS, "mode": mode})
    return MessagePath(cfg, node_config.load_tires(cfg))


def test_a_step_sent_twice_is_no_restart():
    path = make()
    for k in range(5):
        for w in WHEELS:
            path.on_state(w, state(w, k), None)
            path.advance_lockstep()
    path.on_state("front_left", state("front_left", 4), None)     # the same stamp again
    path.advance_lockstep()
    assert path.grid.restarts == 0 and path.grid.model_ns == T0 + 4 * MS
    assert path.grid.wheels["front_left"].steps == 5


def test_a_sample_before_the_newest_but_after_the_oldest_buffered_is_a_restart():
    path = make()
    for k in range(4):          # front_left runs ahead: 0..3 ms buffered, front_right only 0
        path.on_state("front_left", state("front_left", k), None)
    path.on_state("front_right", state("front_right", 0), None)
    assert path.advance_lockstep() == 1 and path.grid.model_ns == T0
    assert path.grid.wheels["front_left"].stamps[0] < T0 + 2 * MS < \
        path.grid.wheels["front_left"].stamps[-1]
    path.on_state("front_left", state("front_left", 2), None)     # before its newest (3 ms)
    assert path.grid.restarts == 1
    assert path.grid.wheels["front_left"].stamps == [T0 + 2 * MS]
    assert path.grid.wheels["front_right"].stamps == [] and path.grid.model_ns is None


def test_a_long_run_keeps_only_what_the_next_substeps_need():
    path = make("timer")
    grid = path.grid
    for k in range(600):        # more substeps than the buffer holds, speed rising
        t = T0 + k * MS
        for w in WHEELS:
            path.on_state(w, state(w, k, v=10.0 + 0.01 * k), t)
        grid.advance_to(t)
        for ch in grid.wheels.values():
            assert len(ch.stamps) == 1
    for ch in grid.wheels.values():
        assert ch.overflow == 0 and ch.steps == 600
        assert abs(ch.output.vx - (10.0 + 5.99) * math.cos(0.01)) < 1e-9


def test_a_gap_of_exactly_max_catchup_is_stepped_through_and_beyond_it_restarts():
    path = make()
    for w in WHEELS:
        path.on_state(w, state(w, 0), None)
    assert path.advance_lockstep() == 1
    for w in WHEELS:                                   # exactly max_catchup_s (1 s) later
        path.on_state(w, state(w, 1000), None)
    assert path.advance_lockstep() == 1000 and path.grid.clock_jumps == 0
    assert path.grid.wheels["front_left"].steps == 1001
    for w in WHEELS:                                   # 1 s + 1 substep later: a new start
        path.on_state(w, state(w, 2001), None)
    assert path.advance_lockstep() == 1 and path.grid.clock_jumps == 1
    assert path.grid.model_ns == T0 + 2001 * MS and path.grid.wheels["front_left"].steps == 1
    assert path.status("front_left", 0)[2]["clock_jumps"] == 1


class FakeWall:
    def __init__(self):
        self.t = 0

    def __call__(self):
        return self.t


def test_a_client_that_pauses_is_stale_not_one_wheel_waited_for():
    """All wheels without input for the next step: no wheel holds up the others."""
    wall = FakeWall()
    cfg = NodeConfig.from_values({"wheels": WHEELS, "mode": "lockstep",
                                  "input_timeout_s": 0.5})
    path = MessagePath(cfg, node_config.load_tires(cfg), wall_ns=wall)
    for k in range(3):
        for w in WHEELS:
            path.on_state(w, state(w, k), None)
            path.advance_lockstep()
    wall.t = 2 * 10**9
    assert path.grid.missing() == []
    for w in WHEELS:
        level, message, _ = path.status(w, 0)
        assert "lock-step waits" not in message and "stale input" in message and level == 1


def test_before_the_first_step_only_the_wheel_without_input_is_missing():
    cfg = NodeConfig.from_values({"wheels": ("a", "b", "c"), "mode": "lockstep"})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    path.on_state("a", cdr.encode_odometry(T0, "odom", "a", *upright_wheel_state(
        15.0, 0.0, 0.0, 0.3, 0.305)), None)
    path.on_state("b", cdr.encode_odometry(T0 + 5 * MS, "odom", "b", *upright_wheel_state(
        15.0, 0.0, 0.0, 0.3, 0.305)), None)
    assert path.advance_lockstep() == 0 and path.grid.model_ns is None
    assert path.grid.missing() == ["c"]
