"""The node's tick, catch-up and step_on_input rules, in process: a TireNode that is never
spun, ticked by hand on a clock the test sets (README "Timing").

"Every period (1 / rate_hz) of model time gets an output, each with its own model stamp:
a tick that comes late first publishes one for each period it passed (on /clock these are
the rate grid's ticks, what offline replay writes), then its own; no two outputs are closer
than half a period. So subscribers get the full output rate on a busy machine too (late
ticks are counted on /diagnostics); the same holds with step_on_input." And a clock jump
forwards by more than max_catchup_s resets the tyres: nothing is stepped or published for
the gap.

No ROS graph is used: the node's publishers are replaced by recorders and its inputs go
through its message path (what its subscriptions hand over), under a namespace of its own.
"""
import contextlib

import pytest

from tire_model.kinematics import upright_wheel_state
from tire_model.ros import cdr

from .ros_harness import in_process_node, wrench_stamp_publishers

rclpy = pytest.importorskip("rclpy", reason="rclpy not installed: run scripts/test.sh")

MS = 1_000_000
P = 10 * MS                         # rate_hz 100
T0 = 1000 * 10**9


class _Clock:
    def __init__(self):
        self.ns = T0

    def now(self):
        return self

    @property
    def nanoseconds(self):
        return self.ns


@pytest.fixture
def make_node():
    made = contextlib.ExitStack()

    def make(**params):
        node = made.enter_context(in_process_node(
            f"tsch4_catch_up_{id(params)}", **{"wheels": ["front_left"], "rate_hz": 100.0,
                                             "substep_s": 0.001, "input_timeout_s": 5.0,
                                             **params}))
        clock = _Clock()
        node.get_clock = lambda: clock
        stamps = []
        node.pub = wrench_stamp_publishers("front_left", stamps)
        return node, clock, stamps

    with made:
        yield make


def _state(t):
    return cdr.encode_odometry(t, "odom", "front_left",
                               *upright_wheel_state(10.0, 0.03, 0.0, 0.30, 0.305))


def _tick(node, clock, t):
    """A tick at clock time t, the input stamped t having arrived just before it."""
    clock.ns = t
    node.path.on_state("front_left", _state(t), t)
    node._tick()


def test_on_time_ticks_publish_one_output_each(make_node):
    node, clock, stamps = make_node()
    for k in range(6):
        _tick(node, clock, T0 + k * P)
    assert stamps == [T0 + k * P for k in range(6)] and node.late_ticks == 0


@pytest.mark.parametrize("late_ms", [6, 8, 15, 19, 27, 35, 48])
def test_a_late_tick_publishes_every_period_it_passed_then_its_own(make_node, late_ms):
    node, clock, stamps = make_node()
    _tick(node, clock, T0)
    _tick(node, clock, T0 + P)
    now = T0 + P + late_ms * MS
    _tick(node, clock, now)
    # the rate grid's ticks it passed, up to half a period before its own, then its own
    passed = [T0 + P + j * P for j in range(1, 10) if T0 + P + j * P < now - P // 2]
    assert stamps == [T0, T0 + P, *passed, now]
    gaps = [b - a for a, b in zip(stamps, stamps[1:])]
    assert min(gaps) >= P // 2


def test_a_tick_more_than_one_and_a_half_periods_after_the_last_is_late(make_node):
    node, clock, stamps = make_node()
    _tick(node, clock, T0)
    _tick(node, clock, T0 + 11 * MS)              # 1.1 periods: jitter, not late
    assert node.late_ticks == 0
    _tick(node, clock, T0 + 11 * MS + 19 * MS)    # 1.9 periods: the tick between is missing
    assert node.late_ticks == 1


def test_a_jump_beyond_max_catchup_publishes_nothing_for_the_gap(make_node):
    node, clock, stamps = make_node()
    for k in range(3):
        _tick(node, clock, T0 + k * P)
    n = len(stamps)
    _tick(node, clock, T0 + 2 * P + 3 * 10**9)     # 3 s on, max_catchup_s 1 s
    assert stamps[n:] == [] and node.path.grid.clock_jumps == 1
    assert node.path.grid.wheels["front_left"].output is None


def test_step_on_input_catches_up_too(make_node):
    node, clock, stamps = make_node(step_on_input=True)
    _tick(node, clock, T0)                          # the timer starts the model time
    for t in (T0 + P, T0 + 4 * P + 3 * MS):         # an input 33 ms after the last
        clock.ns = t
        node._on_state("front_left", _state(t))
    assert stamps == [T0, T0 + P, T0 + 2 * P, T0 + 3 * P, T0 + 4 * P + 3 * MS]
