"""On /clock (``use_sim_time``) tire_node ticks as soon as its clock is set to, or past, the next
time of the rate grid (k / rate_hz), whatever its executor does with the timer (README
"Timing").

Why: rclpy's EventsExecutor (the node's default) can run a sim-time timer twice for one expiry;
each run moves the rcl timer's next expiry one period on, so the expiry after it was skipped,
and the node's outputs for that clock step came only when the clock moved again (a simulator
waiting for them stood still: tests/test_node.py's "no outputs at step 2"). The node now ticks
from a jump callback of its clock, which rclpy runs every time a /clock message sets the time.

In process, never spun: the clock is set as rclpy's TimeSource sets it for a /clock message,
and the node's publishers are replaced by recorders.
"""

import pytest

from tire_model.kinematics import upright_wheel_state
from tire_model.ros import cdr

from .ros_harness import in_process_node, wrench_stamp_publishers

rclpy = pytest.importorskip("rclpy", reason="rclpy not installed: run scripts/test.sh")
from rclpy.time import Time  # noqa: E402

MS = 1_000_000
P = 10 * MS                         # rate_hz 100
T0 = 1000 * 10**9


@pytest.fixture
def sim_node():
    with in_process_node("fnode5_sim_ticks", use_sim_time=True, wheels=["front_left"],
                         rate_hz=100.0, substep_s=0.001, input_timeout_s=5.0) as node:
        stamps = []
        node.pub = wrench_stamp_publishers("front_left", stamps)
        yield node, stamps


def _state(t):
    return cdr.encode_odometry(t, "odom", "front_left",
                               *upright_wheel_state(10.0, 0.03, 0.0, 0.30, 0.305))


def _clock(node, t):
    """What rclpy's TimeSource does with a /clock message of time t."""
    node.get_clock().set_ros_time_override(Time(nanoseconds=t))


def _step(node, t):
    """The input stamped t, then the clock at t."""
    node.path.on_state("front_left", _state(t), t)
    _clock(node, t)


def _timer_run(timer):
    """One run of a timer as rclpy's executors do it: rcl_timer_call, then the callback."""
    timer.handle.call_timer()
    timer.callback()


def test_each_clock_step_gets_its_outputs_at_once(sim_node):
    node, stamps = sim_node
    for k in range(6):
        _step(node, T0 + k * P)
        assert stamps and stamps[-1] == T0 + k * P, f"no output when the clock reached step {k}"
    assert stamps == [T0 + k * P for k in range(6)]
    assert node.ticks == 6


def test_a_timer_run_twice_for_one_expiry_skips_no_step(sim_node):
    node, stamps = sim_node
    _step(node, T0)
    _timer_run(node.timer)
    _timer_run(node.timer)            # the EventsExecutor's second dispatch of that expiry
    # the premise: the rcl timer itself would now skip T0 + P
    assert node.timer.time_until_next_call() > P
    _step(node, T0 + P)
    _step(node, T0 + 2 * P)
    assert stamps == [T0, T0 + P, T0 + 2 * P]


def test_a_clock_finer_than_the_rate_ticks_once_a_period(sim_node):
    node, stamps = sim_node
    for k in range(51):               # 1 ms clock steps, 100 Hz rate
        _step(node, T0 + k * MS)
    assert stamps == [T0 + k * P for k in range(6)]
    assert node.ticks == 6


def test_coalesced_clock_steps_are_caught_up(sim_node):
    node, stamps = sim_node
    _step(node, T0)
    for k in range(1, 4):             # three steps' inputs, one clock message for them all
        node.path.on_state("front_left", _state(T0 + k * P), T0)
    _clock(node, T0 + 3 * P)
    assert stamps == [T0, T0 + P, T0 + 2 * P, T0 + 3 * P]


def test_the_clock_set_back_resets_the_tyres(sim_node):
    node, stamps = sim_node
    for k in range(3):
        _step(node, T0 + k * P)
    _clock(node, T0 - 5 * 10**9)
    assert node.path.grid.clock_jumps == 1 and stamps == [T0, T0 + P, T0 + 2 * P]
