"""Each input limit of README "Input limits" at its documented value, in every component it
names, with the documented rejection kind.

| kind | rejected when | (README) |
| non_finite | a NaN or infinite number in pose or twist |
| position | |x|, |y| or |z| of the wheel centre above 1e7 m, or the centre below the road
  surface (z < road_height) |
| speed | wheel-centre speed above 150 m/s |
| spin | wheel angular velocity above 1000 rad/s |
| inclination | spin axis inclined more than 60 deg to the road plane (camber beyond +-60) |
"""
import math

import pytest

from tire_model import node_config
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath
from tire_model.tire_grid import InputRejected, sample_from_wheel_state

R0 = 0.3165
UP = (0.0, 0.0, 0.0, 1.0)


def _kind(pos=(0.0, 0.0, 0.30), quat=UP, lin=(10.0, 0.0, 0.0), ang=(0.0, 30.0, 0.0),
          road_height=0.0):
    """None if accepted, else the rejection kind."""
    try:
        sample_from_wheel_state(0, pos, quat, lin, ang, R0, road_height)
    except InputRejected as exc:
        return exc.kind
    return None


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_position_limit_in_each_coordinate(axis):
    # (z only upwards: below the road is a position rejection anyway)
    for value, kind in ((0.99e7, None), (1.01e7, "position"), (-1.01e7, "position")):
        if axis == 2 and value < 0:
            continue
        pos = [0.0, 0.0, 0.30]
        pos[axis] = value
        assert _kind(pos=pos) == kind, (axis, value)


@pytest.mark.parametrize("direction", [(1, 0, 0), (0, 1, 0), (0, 0, 1), (0.6, 0, 0.8)])
def test_speed_limit_150_in_any_direction(direction):
    for speed, kind in ((149.0, None), (151.0, "speed")):
        lin = tuple(speed * d for d in direction)
        assert _kind(lin=lin) == kind, (direction, speed)


@pytest.mark.parametrize("direction", [(0, 1, 0), (1, 0, 0), (0, 0, 1), (0, 0.6, 0.8)])
def test_spin_limit_1000_in_any_direction(direction):
    for spin, kind in ((990.0, None), (1010.0, "spin")):
        ang = tuple(spin * d for d in direction)
        assert _kind(ang=ang) == kind, (direction, spin)


def test_exactly_at_a_limit_is_not_above_it():
    assert _kind(pos=(1e7, -1e7, 0.30)) is None
    assert _kind(lin=(150.0, 0.0, 0.0)) is None and _kind(lin=(0.0, 0.0, -150.0)) is None
    assert _kind(ang=(0.0, 1000.0, 0.0)) is None and _kind(ang=(-1000.0, 0.0, 0.0)) is None


def test_a_spin_above_the_speed_limit_but_below_its_own_is_accepted():
    assert _kind(ang=(0.0, 400.0, 0.0)) is None          # 400 rad/s > 150, < 1000


@pytest.mark.parametrize("deg", [59.5, -59.5, 60.5, -60.5])
def test_inclination_limit_on_both_sides(deg):
    g = math.radians(deg)
    quat = (math.sin(g / 2), 0.0, 0.0, math.cos(g / 2))
    assert _kind(quat=quat, pos=(0.0, 0.0, 0.30)) == (None if abs(deg) < 60 else "inclination")


@pytest.mark.parametrize("slot", range(13))
@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_any_non_finite_number_in_pose_or_twist(slot, bad):
    v = [0.0, 0.0, 0.30, 0.0, 0.0, 0.0, 1.0, 10.0, 0.0, 0.0, 0.0, 30.0, 0.0]
    v[slot] = bad
    assert _kind(pos=v[0:3], quat=v[3:7], lin=v[7:10], ang=v[10:13]) == "non_finite"


def test_below_a_raised_road_is_a_position_rejection():
    assert _kind(pos=(0.0, 0.0, 1.25), road_height=1.0) is None
    assert _kind(pos=(0.0, 0.0, 0.9), road_height=1.0) == "position"
    assert _kind(pos=(0.0, 0.0, -0.5), road_height=-1.0) is None
    cfg = NodeConfig.from_values({"wheels": ("front_left",), "road_height": 1.0})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    raw = cdr.encode_odometry(0, "odom", "front_left", (0.0, 0.0, 0.9), UP, (10.0, 0.0, 0.0),
                              (0.0, 30.0, 0.0))
    assert path.on_state("front_left", raw, None) is None
    assert path.stats["front_left"].rejected == {"position": 1}


def test_prescribed_load_limit_is_ten_fnomin():
    """README: "load: prescribed load not finite, negative, or above 10 FNOMIN" (4000 N)."""
    cfg = NodeConfig.from_values({"wheels": ("front_left",), "load_source": "topic"})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    assert path.tir["front_left"].FNOMIN == 4000.0
    for fz, ok in ((39_900.0, True), (40_000.0, True), (40_100.0, False), (-0.5, False)):
        raw = cdr.encode_wrench_stamped(0, "front_left_contact", (0, 0, fz), (0, 0, 0))
        assert path.on_load("front_left", raw) == ok, fz
    assert path.stats["front_left"].rejected == {"load": 2}
    assert "[0, 40000] N (10 FNOMIN)" in path.stats["front_left"].reason
