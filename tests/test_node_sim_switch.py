"""tire_node's timer ticks on the system clock and its clock's jumps tick on /clock
(README "Timing"); which one is kept as ROS time is switched on and off at run time
(``use_sim_time``), in process, never spun (as tests/test_node_sim_ticks.py).

The node reads the switch at every timer tick from a flag its jump callback keeps, not from
the clock (2-2.5 us a tick on the default four-wheel node at 1 kHz): the flag must follow
the switch both ways, or the node would tick twice a period, or not at all. Switching on
does not tick by itself: the clock is at 0 (or a stale time) until the first /clock message,
and a tick there was a second clock jump (review5)."""
import pytest

from .ros_harness import in_process_node

rclpy = pytest.importorskip("rclpy", reason="rclpy not installed: run scripts/test.sh")
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.time import Time  # noqa: E402

T0 = 1000 * 10**9


@pytest.fixture
def node():
    with in_process_node("review5_sim_switch", wheels=["front_left"]) as n:
        yield n


def test_the_timer_ticks_only_while_ros_time_is_off(node):
    node.timer.callback()
    assert node.ticks == 1                                   # system clock: the timer ticks
    assert node.set_parameters([Parameter("use_sim_time", value=True)])[0].successful
    assert node.get_clock().ros_time_is_active
    assert node.ticks == 1 and node.path.grid.clock_jumps == 0   # no tick at the switch
    node.timer.callback()
    assert node.ticks == 1                                   # on /clock: not the timer ...
    node.get_clock().set_ros_time_override(Time(nanoseconds=T0))
    assert node.ticks == 2                                   # ... the clock's jump
    assert node.path.grid.clock_jumps == 1                   # from the system clock: one jump
    assert node.set_parameters([Parameter("use_sim_time", value=False)])[0].successful
    assert not node.get_clock().ros_time_is_active
    node.timer.callback()
    assert node.ticks == 3                                   # the timer again
