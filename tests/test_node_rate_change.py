"""``rate_hz`` changed at run time (README parameter table: "timer rate [Hz], 1 to 10000",
settable at run time) takes effect: the node's timer then fires every 1 / rate_hz, and every
period of model time from then on gets an output at its own stamp (README "Timing").

Written after set E's run, for its one miss (e-node-rate-old: the timer re-created at the
old rate). In process, no ROS graph: the node of tests/test_sched_node_catch_up.py.
"""
import pytest

rclpy = pytest.importorskip("rclpy", reason="rclpy not installed: run scripts/test.sh")
from rclpy.parameter import Parameter  # noqa: E402

from .test_sched_node_catch_up import MS, P, T0, _tick, make_node  # noqa: E402,F401


@pytest.mark.parametrize("rate_hz", [250.0, 40.0, 1000.0])
def test_a_new_rate_retimes_the_timer_and_the_outputs(make_node, rate_hz):
    node, clock, stamps = make_node()
    assert node.timer.timer_period_ns == 10 * MS             # 100 Hz to start with
    for k in range(3):
        _tick(node, clock, T0 + k * P)
    res = node.set_parameters([Parameter("rate_hz", value=rate_hz)])
    assert all(r.successful for r in res)
    period = int(round(1e9 / rate_hz))
    assert node.timer.timer_period_ns == period
    del stamps[:]
    start = T0 + 2 * P
    for k in range(1, 6):
        _tick(node, clock, start + k * period)
    assert stamps == [start + k * period for k in range(1, 6)]
