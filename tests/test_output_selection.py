"""The ``outputs`` parameter: which output topics are published, and at what rate.

Decimation runs on model time (the first output of each 1/HZ window), so a replay of the
same inputs publishes exactly the messages the node published.
"""
import math

import pytest

from tire_model import node_config
from tire_model.kinematics import upright_wheel_state
from tire_model.node_config import ConfigError, NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath

MS = 1_000_000
T0 = 100 * 10**9


def run(outputs, ticks_ms):
    """Valid 1 kHz states, the grid advanced to each tick; {kind: [stamps published]}."""
    cfg = NodeConfig.from_values({"wheels": ("front_left",), "outputs": outputs})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    p, q, v, w = upright_wheel_state(16.6, math.radians(2.0), 0.01, 0.30, 0.305)
    got = {"wrench": [], "contact_wrench": [], "slip": []}
    for k in range(max(ticks_ms) + 1):
        path.on_state("front_left", cdr.encode_odometry(T0 + k * MS, "odom", "front_left",
                                                        p, q, v, w), T0 + k * MS)
        if k in ticks_ms:
            path.advance_to(T0 + k * MS)
            for wheel, kind, raw in path.outputs():
                assert wheel == "front_left"
                stamp = (cdr.decode_wrench_stamped(raw)[0] if kind != "slip"
                         else round(cdr_slip_time(raw) * 1e9))
                got[kind].append(stamp - T0)
    return got


def cdr_slip_time(raw):
    from tire_model.tire_grid import SLIP_FIELDS
    import struct
    return struct.unpack_from("<d", raw, len(raw) - 8 * len(SLIP_FIELDS))[0]


def test_default_publishes_every_kind_at_every_step():
    got = run(("wrench", "contact_wrench", "slip"), range(0, 30))
    for kind in got:
        assert got[kind] == [k * MS for k in range(30)]


def test_decimated_kind_publishes_the_first_step_of_each_window():
    # ticks every 1 ms, but one late tick at 23 ms covers 21..23 ms (steps 21, 22, 23 run,
    # the output is the last one's): the 20-30 ms window's first output is at 20 ms
    ticks = [t for t in range(0, 60) if t not in (21, 22)]
    got = run(("wrench", "slip@100"), ticks)
    assert got["contact_wrench"] == []
    assert got["wrench"] == [t * MS for t in ticks]
    assert got["slip"] == [t * MS for t in (0, 10, 20, 30, 40, 50)]
    # a late tick that jumps over a window's start publishes at its own time
    ticks = [t for t in range(0, 60) if t not in range(8, 13)]
    assert run(("slip@100",), ticks)["slip"] == [t * MS for t in (0, 13, 20, 30, 40, 50)]


@pytest.mark.parametrize("bad", [("slip@0",), ("slip@x",), ("torque",), ("slip", "slip@10"),
                                 ("wrench@-5",)])
def test_invalid_outputs_are_refused_naming_the_parameter(bad):
    with pytest.raises(ConfigError, match="'outputs'"):
        NodeConfig.from_values({"outputs": bad})
    cfg = NodeConfig.from_values({})
    with pytest.raises(ConfigError, match="'outputs'"):
        cfg.replace(outputs=list(bad))


def test_outputs_change_at_run_time():
    cfg = NodeConfig.from_values({"wheels": ("front_left",)})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    path.reconfigure(cfg.replace(outputs=["contact_wrench"]))
    assert path.cfg.outputs == ("contact_wrench",)
    p, q, v, w = upright_wheel_state(16.6, 0.0, 0.0, 0.30, 0.305)
    path.on_state("front_left", cdr.encode_odometry(T0, "odom", "front_left", p, q, v, w), T0)
    path.advance_to(T0)
    assert [kind for _, kind, _ in path.outputs()] == ["contact_wrench"]
